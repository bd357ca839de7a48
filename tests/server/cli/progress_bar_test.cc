#include "cli/progress_bar.h"

#include <gtest/gtest.h>

#include <chrono>
#include <sstream>

namespace lakewatch {
namespace {

using std::chrono::seconds;
using std::chrono::steady_clock;

// A clock the test moves by hand.
struct FakeClock {
  steady_clock::time_point now{};
  ProgressBar::Clock Get() {
    return [this] { return now; };
  }
};

TEST(ProgressBar, RateAndEtaCountOnlyTheWorkSinceTheFirstUpdate) {
  FakeClock clock;
  std::ostringstream out;
  ProgressBar bar(out, /*terminal=*/false, "train", "episodes", /*enabled=*/true, clock.Get());
  clock.now += seconds(50);  // the bar is made before the work starts: this wait is not counted
  bar.Update(1000, 2000);    // a resumed run: 1 000 episodes were done by an earlier process
  EXPECT_EQ(out.str(), "train [###############...............] 1000/2000 episodes\n");
  out.str("");
  clock.now += seconds(10);
  bar.Update(1100, 2000);  // the same tenth: a log gets no line
  EXPECT_EQ(out.str(), "");
  clock.now += seconds(10);
  bar.Update(1200, 2000);  // 200 episodes in 20 s: 10 a second, 800 left
  EXPECT_EQ(out.str(),
            "train [##################............] 1200/2000 episodes, 10.0/s, ETA 80 s\n");
}

TEST(ProgressBar, TerminalRedrawsOneLineAtMostTenTimesASecond) {
  FakeClock clock;
  std::ostringstream out;
  ProgressBar bar(out, /*terminal=*/true, "evaluate", "episodes", /*enabled=*/true, clock.Get());
  bar.Update(0, 4);
  clock.now += std::chrono::milliseconds(50);
  bar.Update(1, 4);  // too soon after the last draw
  clock.now += std::chrono::milliseconds(150);
  bar.Update(2, 4);  // 2 episodes in 0.2 s
  clock.now += std::chrono::milliseconds(10);
  bar.Update(4, 4);  // the end is always drawn
  bar.Finish();
  EXPECT_EQ(out.str(),
            "\revaluate [..............................] 0/4 episodes\033[K"
            "\revaluate [###############...............] 2/4 episodes, 10.0/s, ETA 0 s\033[K"
            "\revaluate [##############################] 4/4 episodes, 19.0/s, ETA 0 s\033[K\n");
}

TEST(ProgressBar, DisabledPrintsNothing) {
  std::ostringstream out;
  ProgressBar bar(out, false, "train", "episodes", /*enabled=*/false);
  bar.Update(5, 10);
  bar.Finish();
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace lakewatch
