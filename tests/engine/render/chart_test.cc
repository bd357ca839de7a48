#include "render/chart.h"

#include <gtest/gtest.h>

namespace lakewatch {
namespace {

TEST(Chart, BoxStatsByHand) {
  // Sorted 1 2 3 4 5 100: q1 at 1.25 -> 2.25, median at 2.5 -> 3.5, q3 at 3.75 -> 4.75;
  // IQR 2.5: whiskers within [-1.5, 8.5] -> 1 and 5; 100 is an outlier.
  const BoxStats b = ComputeBoxStats({5, 1, 100, 3, 2, 4});
  EXPECT_DOUBLE_EQ(b.q1, 2.25);
  EXPECT_DOUBLE_EQ(b.median, 3.5);
  EXPECT_DOUBLE_EQ(b.q3, 4.75);
  EXPECT_DOUBLE_EQ(b.low, 1.0);
  EXPECT_DOUBLE_EQ(b.high, 5.0);
  const BoxStats one = ComputeBoxStats({7});
  EXPECT_DOUBLE_EQ(one.median, 7.0);
  EXPECT_DOUBLE_EQ(one.low, 7.0);
}

int CountColour(const Image& img, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y) == c;
  return n;
}

TEST(Chart, LineAndBoxChartsDrawTheirSeriesColours) {
  OffscreenContext* context = OffscreenContext::ForThisThread().value();
  LineChart line{
      "t",
      "step",
      "RMSE",
      {{"a", {0.2, 0.15, 0.1, 0.08}, {0.02, 0.02, 0.01, 0.01}}, {"b", {0.25, 0.2, 0.18, 0.17}, {}}},
      {}};
  const Image l = RenderLineChart(*context, line, 400, 300).take();
  EXPECT_GT(CountColour(l, SeriesColour(0)), 100);  // line and legend swatch
  EXPECT_GT(CountColour(l, SeriesColour(1)), 100);
  BoxChart box{"t", "RMSE", {{"a", {1, 2, 3, 4, 5}}, {"b", {2, 3, 4, 5, 9}}}};
  const Image b = RenderBoxChart(*context, box, 400, 300).take();
  EXPECT_GT(CountColour(b, SeriesColour(0)), 500);  // a filled box
  EXPECT_GT(CountColour(b, SeriesColour(1)), 500);
  EXPECT_FALSE(RenderLineChart(*context, LineChart{}, 400, 300).ok());
  // Uneven x values (training episodes of each evaluation) move the points.
  LineChart spaced = line;
  spaced.x = {250, 500, 750, 2000};
  const Image sp = RenderLineChart(*context, spaced, 400, 300).take();
  EXPECT_NE(sp.rgb, l.rgb);
  spaced.x = {250, 500};
  EXPECT_EQ(RenderLineChart(*context, spaced, 400, 300).message(),
            "chart: fewer x values than points");
  EXPECT_FALSE(RenderBoxChart(*context, BoxChart{}, 400, 300).ok());
}

}  // namespace
}  // namespace lakewatch
