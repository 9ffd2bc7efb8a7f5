// Progress of a long loop, on stderr: percent, rate, ETA.
//
// On a terminal the line is redrawn at most once a second; otherwise (logs, CI) one line is
// printed per 10 % so that a log file stays short. `--quiet` silences every reporter.
//
//   Progress progress("impacts", cases.size());
//   for (...) { ...; progress.advance(); }
//   progress.finish();
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace clinker {

class Progress {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  struct Output {
    std::ostream* stream;  // nullptr: stderr
    bool terminal;
    Clock clock;  // empty: steady_clock::now
  };

  // Reporting is off for every Progress created after set_enabled(false) (--quiet).
  static void set_enabled(bool enabled);

  Progress(std::string label, std::size_t total);
  Progress(std::string label, std::size_t total, Output output);  // for tests
  ~Progress();

  void advance(std::size_t steps = 1);
  // Marks work done before this process (a restart from a checkpoint): it counts towards the
  // percentage but not the rate, so the ETA is that of the work still to do.
  void resume(std::size_t steps);
  // The expected relative cost of each item still to come, in the order they will be advanced
  // (e.g. a campaign's large samples cost 10x its small ones). The ETA then extrapolates the
  // time per unit of cost, not per item; items beyond the list count as the last one. Call it
  // before the first advance (after any resume).
  void expect_work(std::vector<double> work);
  // The work turned out to be `total` (a mill warm-up that reached steady power before its
  // longest allowance): the percentage and the ETA count towards the new total from now on.
  void set_total(std::size_t total);
  // Erases a progress line drawn on a terminal, so that a log line written next starts at the
  // beginning of its own line; the next advance draws the progress again. Nothing otherwise.
  void clear();
  // Prints the final line (elapsed time and mean rate). Called by the destructor if needed.
  void finish();

 private:
  void print(bool final);
  double remaining_seconds(double elapsed) const;

  std::string label_;
  std::size_t total_, done_ = 0, resumed_ = 0;
  Output output_;
  bool enabled_, finished_ = false, drawn_ = false;  // drawn_: a redrawn line is on screen
  std::chrono::steady_clock::time_point start_, last_print_;
  int last_decile_ = 0;
  std::vector<double> work_;   // expected cost of the items after work_base_
  std::size_t work_base_ = 0;  // done_ when expect_work was called
};

// "1h02m", "3m07s", "12.3s": durations for people.
std::string format_duration(double seconds);

}  // namespace clinker
