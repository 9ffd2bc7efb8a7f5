#include "core/progress.h"

#include <gtest/gtest.h>

#include <sstream>

namespace clinker {
namespace {

using namespace std::chrono_literals;

struct FakeClock {
  std::chrono::steady_clock::time_point now{};
  Progress::Clock fn() {
    return [this] { return now; };
  }
};

int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Progress, NonTerminalPrintsOneLinePerTenPercent) {
  std::ostringstream out;
  FakeClock clock;
  {
    Progress p("impacts", 1000, {&out, false, clock.fn()});
    for (int i = 0; i < 1000; ++i) {
      clock.now += 10ms;
      p.advance();
    }
  }
  // 10 %, 20 %, ..., 90 %, then the final line.
  EXPECT_EQ(count_lines(out.str()), 10) << out.str();
  EXPECT_NE(out.str().find("impacts:  50% (500/1000) 100/s ETA 5.0s"), std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("impacts: 1000 done in 10.0s (100/s)"), std::string::npos);
}

TEST(Progress, ResumedWorkCountsInThePercentageNotInTheRate) {
  std::ostringstream out;
  FakeClock clock;
  {
    Progress p("mill", 1000, {&out, false, clock.fn()});
    p.resume(500);  // restarted halfway: no line, and no credit for speed
    for (int i = 0; i < 500; ++i) {
      clock.now += 10ms;
      p.advance();
    }
  }
  EXPECT_EQ(count_lines(out.str()), 5) << out.str();  // 60 %, ..., 90 %, final
  EXPECT_NE(out.str().find("mill:  60% (600/1000) 100/s ETA 4.0s"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("mill: 500 done in 5.0s (100/s), 500 before the restart"),
            std::string::npos)
      << out.str();
}

TEST(Progress, ExpectedWorkWeightsTheEta) {
  // Five cheap items, then five that cost 9x as much (a campaign's small samples first): after
  // the cheap half a per-item ETA would say 0.5 s; per unit of expected cost it is 4.5 s.
  std::ostringstream out;
  FakeClock clock;
  {
    Progress p("cases", 10, {&out, false, clock.fn()});
    const std::vector<double> work{1, 1, 1, 1, 1, 9, 9, 9, 9, 9};
    p.expect_work(work);
    for (double w : work) {
      clock.now += std::chrono::milliseconds(static_cast<int>(100 * w));
      p.advance();
    }
  }
  EXPECT_NE(out.str().find("cases:  50% (5/10) 10/s ETA 4.5s"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("cases:  90% (9/10) 2.2/s ETA 0.9s"), std::string::npos) << out.str();
}

TEST(Progress, TerminalRedrawsAtMostOncePerSecond) {
  std::ostringstream out;
  FakeClock clock;
  Progress p("steps", 100000, {&out, true, clock.fn()});
  for (int i = 0; i < 100000; ++i) {
    clock.now += 100us;  // 10 s in all
    p.advance();
  }
  p.finish();
  const std::string text = out.str();
  auto redraws = std::count(text.begin(), text.end(), '\r');
  EXPECT_GE(redraws, 9);
  EXPECT_LE(redraws, 11);
}

TEST(Progress, ASmallerTotalCountsThePercentageAndTheEtaTowardsIt) {
  // A mill warm-up allowed 6 revolutions that reached steady power after 3: the run is shorter
  // than the progress first expected.
  std::ostringstream out;
  FakeClock clock;
  {
    Progress p("mill", 1000, {&out, false, clock.fn()});
    for (int i = 0; i < 300; ++i) {
      clock.now += 10ms;
      p.advance();
    }
    p.set_total(500);  // 60 % of it done: no line for the deciles skipped
    for (int i = 0; i < 200; ++i) {
      clock.now += 10ms;
      p.advance();
    }
  }
  EXPECT_EQ(count_lines(out.str()), 7) << out.str();  // 10, 20, 30 %; 70, 80, 90 %; final
  EXPECT_NE(out.str().find("mill:  30% (300/1000) 100/s ETA 7.0s"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("mill:  80% (400/500) 100/s ETA 1.0s"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("mill: 500 done in 5.0s (100/s)"), std::string::npos) << out.str();
}

TEST(Progress, ClearErasesTheTerminalLineAndTheNextAdvanceDrawsItAgain) {
  std::ostringstream out;
  FakeClock clock;
  clock.now += 10s;
  Progress p("steps", 100, {&out, true, clock.fn()});
  p.clear();  // nothing drawn yet: nothing to erase
  EXPECT_TRUE(out.str().empty());
  clock.now += 2s;
  p.advance();
  ASSERT_NE(out.str().find("steps:   1% (1/100)"), std::string::npos) << out.str();
  p.clear();
  const std::string erased = out.str();
  EXPECT_EQ(erased.substr(erased.size() - 4), "\r\x1b[K");
  out << "[10:00:00] info: a log line\n";  // what a logger writes next
  clock.now += 1ms;                        // well within the second between redraws
  p.advance();
  EXPECT_NE(out.str().find("a log line\n\rsteps:   2% (2/100)"), std::string::npos) << out.str();
  std::ostringstream log;
  Progress q("steps", 100, {&log, false, clock.fn()});
  q.advance(50);
  const std::string before = log.str();
  q.clear();  // a log file has no line to erase
  EXPECT_EQ(log.str(), before);
}

TEST(Progress, DisabledPrintsNothing) {
  std::ostringstream out;
  Progress::set_enabled(false);
  {
    Progress p("quiet", 10, {&out, false, {}});
    for (int i = 0; i < 10; ++i) p.advance();
  }
  Progress::set_enabled(true);
  EXPECT_TRUE(out.str().empty());
}

TEST(Progress, Durations) {
  EXPECT_EQ(format_duration(12.34), "12.3s");
  EXPECT_EQ(format_duration(187), "3m07s");
  EXPECT_EQ(format_duration(3720), "1h02m");
}

}  // namespace
}  // namespace clinker
