#include "core/progress.h"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <iostream>

namespace clinker {
namespace {
std::atomic<bool> g_enabled{true};
}

void Progress::set_enabled(bool enabled) { g_enabled = enabled; }

std::string format_duration(double seconds) {
  if (seconds < 60) return fmt::format("{:.1f}s", seconds);
  auto s = static_cast<long>(seconds + 0.5);
  if (s < 3600) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

Progress::Progress(std::string label, std::size_t total)
    : Progress(std::move(label), total, Output{nullptr, ::isatty(STDERR_FILENO) == 1, {}}) {}

Progress::Progress(std::string label, std::size_t total, Output output)
    : label_(std::move(label)), total_(total), output_(std::move(output)), enabled_(g_enabled) {
  if (!output_.clock) output_.clock = [] { return std::chrono::steady_clock::now(); };
  if (output_.stream == nullptr) output_.stream = &std::cerr;
  start_ = last_print_ = output_.clock();
}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t steps) {
  done_ += steps;
  if (!enabled_ || total_ == 0) return;
  if (output_.terminal) {
    if (output_.clock() - last_print_ >= std::chrono::seconds(1)) print(false);
  } else {
    int decile = static_cast<int>(10 * done_ / total_);
    if (decile > last_decile_ && done_ < total_) {
      last_decile_ = decile;
      print(false);
    }
  }
}

void Progress::resume(std::size_t steps) {
  done_ += steps;
  resumed_ += steps;
  last_decile_ = total_ > 0 ? static_cast<int>(10 * done_ / total_) : 0;
}

void Progress::set_total(std::size_t total) {
  total_ = std::max(total, done_);
  last_decile_ = total_ > 0 ? static_cast<int>(10 * done_ / total_) : 0;
}

void Progress::clear() {
  if (!enabled_ || !output_.terminal || !drawn_) return;
  *output_.stream << '\r' << "\x1b[K";
  output_.stream->flush();
  drawn_ = false;
  last_print_ = output_.clock() - std::chrono::seconds(1);  // the next advance redraws at once
}

void Progress::expect_work(std::vector<double> work) {
  work_ = std::move(work);
  work_base_ = done_;
}

double Progress::remaining_seconds(double elapsed) const {
  const std::size_t here = done_ - resumed_;
  if (here == 0 || elapsed <= 0) return -1;
  if (work_.empty())
    return static_cast<double>(total_ - done_) * elapsed / static_cast<double>(here);
  // Cost of the i-th item after work_base_ (the last entry stands for any beyond the list).
  auto cost = [&](std::size_t i) { return work_[std::min(i, work_.size() - 1)]; };
  double done = 0, left = 0;
  for (std::size_t i = 0; i < done_ - work_base_; ++i) done += cost(i);
  for (std::size_t i = done_ - work_base_; i < total_ - work_base_; ++i) left += cost(i);
  return done > 0 ? left * elapsed / done : -1;
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) print(true);
}

void Progress::print(bool final) {
  auto now = output_.clock();
  last_print_ = now;
  double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::size_t here = done_ - resumed_;  // the work of this process
  double rate = elapsed > 0 ? static_cast<double>(here) / elapsed : 0.0;
  std::string line;
  if (final) {
    line = resumed_ > 0 ? fmt::format("{}: {} done in {} ({:.3g}/s), {} before the restart", label_,
                                      here, format_duration(elapsed), rate, resumed_)
                        : fmt::format("{}: {} done in {} ({:.3g}/s)", label_, done_,
                                      format_duration(elapsed), rate);
  } else {
    double percent = 100.0 * static_cast<double>(done_) / static_cast<double>(total_);
    const double left = remaining_seconds(elapsed);
    std::string eta = left >= 0 ? format_duration(left) : std::string("?");
    line = fmt::format("{}: {:3.0f}% ({}/{}) {:.3g}/s ETA {}", label_, percent, done_, total_, rate,
                       eta);
  }
  std::ostream& out = *output_.stream;
  if (output_.terminal) {
    out << '\r' << line << "\x1b[K";  // redraw in place, erase the rest of the old line
    if (final) out << '\n';
    drawn_ = !final;
  } else {
    out << line << '\n';
  }
  out.flush();
}

}  // namespace clinker
