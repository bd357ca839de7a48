#include "render/figure_export.h"

#include <gtest/gtest.h>

#include "render/colormap.h"

namespace lakewatch {
namespace {

// The quoted value after each `prefix` (`<polyline points=` -> every polyline's points), in
// order. Plain string search: std::regex's GCC 12 headers trip -Wmaybe-uninitialized in the
// sanitizer build.
std::vector<std::string> Values(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  const std::string open = prefix + "\"";
  for (size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
    const size_t from = at + open.size(), to = text.find('"', from);
    if (to == std::string::npos) break;
    out.push_back(text.substr(from, to - from));
  }
  return out;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string Hex(const Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

LineChart TwoSeries() {
  return {
      "RMSE <all>",
      "step",
      "RMSE",
      {{"a", {0.2, 0.15, 0.1, 0.08}, {0.02, 0.02, 0.01, 0.01}}, {"b", {0.25, 0.2, 0.18, 0.17}, {}}},
      {}};
}

// 400x300: text size 10, plot [50, 385] x [30, 255]; y from min(mean - ci) = 0.07 to
// max(mean + ci) = 0.25, padded by 0.009: Y(0.2) = 255 - (0.2 - 0.061) / 0.198 * 225 = 97.05.
TEST(FigureExport, ALineChartsSvgPlacesEachPointByHand) {
  const std::string svg = LineChartSvg(TwoSeries(), 400, 300).take();
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"400\" height=\"300\"", 0),
            0u);
  EXPECT_NE(svg.find(">RMSE &lt;all&gt;</text>"), std::string::npos);  // the title, escaped
  const std::vector<std::string> lines = Values(svg, "<polyline points=");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].substr(0, lines[0].find(' ')), "50,97.05");
  EXPECT_EQ(lines[1], "50,40.23 161.67,97.05 273.33,119.77 385,131.14 ");
  // One band (series a's), translucent, in its colour; b has none.
  const std::vector<std::string> bands = Values(svg, "<polygon points=");
  ASSERT_EQ(bands.size(), 1u);
  EXPECT_NE(svg.find("fill=\"" + Hex(SeriesColour(0)) + "\" fill-opacity=\"0.24\""),
            std::string::npos);
  EXPECT_EQ(LineChartSvg(LineChart{}, 400, 300).message(), "chart: no series");
  EXPECT_EQ(LineChartSvg(TwoSeries(), 10, 300).message(),
            "figure: 10x300 is not a size to draw (16 to 8192 pixels a side)");
}

// The SVG's shapes sit where the PNG's pixels are: halfway between b's points 1 and 2
// (217.5, 108.41) the PNG has b's colour.
TEST(FigureExport, TheSvgsLinesRunWhereThePngsPixelsAre) {
  OffscreenContext* context = OffscreenContext::ForThisThread().value();
  const Image png = RenderLineChart(*context, TwoSeries(), 400, 300).take();
  int hits = 0;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) hits += png.at(217 + dx, 108 + dy) == SeriesColour(1);
  EXPECT_GT(hits, 0);
  int far = 0;  // and not 20 pixels above it
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) far += png.at(217 + dx, 88 + dy) == SeriesColour(1);
  EXPECT_EQ(far, 0);
}

TEST(FigureExport, ChartsCsvHoldTheirDataByHand) {
  EXPECT_EQ(
      LineChartCsv(TwoSeries()).take(),
      "step,a,a ci95,b\n0,0.2,0.02,0.25\n1,0.15,0.02,0.2\n2,0.1,0.01,0.18\n3,0.08,0.01,0.17\n");
  LineChart spaced = TwoSeries();
  spaced.x = {250, 500, 750, 2000};
  spaced.series[0].label = "a, \"smoothed\"";
  const std::string spaced_csv = LineChartCsv(spaced).take();
  EXPECT_EQ(spaced_csv.substr(0, spaced_csv.find('\n', spaced_csv.find('\n') + 1) + 1),
            "step,\"a, \"\"smoothed\"\"\",\"a, \"\"smoothed\"\" ci95\",b\n250,0.2,0.02,0.25\n");
  EXPECT_FALSE(LineChartCsv(LineChart{}).ok());
  const BoxChart box{"t", "RMSE at 100%", {{"ddqn", {0.03, 0.031}}, {"pso", {0.06}}}};
  EXPECT_EQ(BoxChartCsv(box), "group,RMSE at 100%\nddqn,0.03\nddqn,0.031\npso,0.06\n");
  const std::string svg = BoxChartSvg(box, 400, 300).take();
  EXPECT_EQ(Count(svg, "fill=\"" + Hex(SeriesColour(0)) + "\""), 1);  // one box each
  EXPECT_EQ(Count(svg, "fill=\"" + Hex(SeriesColour(1)) + "\""), 1);
  EXPECT_NE(svg.find(">pso</text>"), std::string::npos);
  EXPECT_EQ(BoxChartSvg(BoxChart{}, 400, 300).message(), "chart: no groups");
}

// A 2 x 3 grid in 300 x 200 with no words: text size 11, margins 6.6, cells of 93.4 from
// (6.6, 6.6). Row 0: land, then two cells of 0.5 (one run: one rectangle); row 1: 1.0,
// 0.5, land (three). One vehicle from (0, 1) to (1, 1).
TEST(FigureExport, AFramesSvgMergesRunsAndDrawsThePathAtCellCentres) {
  MapSnapshot s;
  s.rows = 2, s.cols = 3;
  s.water = {0, 1, 1, 1, 1, 0};
  s.values = {0, 0.5, 0.5, 1.0, 0.5, 0};
  s.trajectories = {{{0, 1}, {1, 1}}};
  s.sds = {0.05};
  const std::string svg = FrameSvg(s, FrameText{}, 300, 200).take();
  EXPECT_EQ(Count(svg, "<rect "), 1 + 5 + 1);  // background, 5 runs, the start's square
  const std::string half = Hex(Colormap::Contamination()(0.5));
  EXPECT_NE(svg.find("<rect x=\"100\" y=\"6.6\" width=\"186.8\" height=\"93.4\" fill=\"" + half),
            std::string::npos);
  EXPECT_NE(svg.find("<rect x=\"6.6\" y=\"6.6\" width=\"93.4\" height=\"93.4\" fill=\"" +
                     Hex(kLandColour)),
            std::string::npos);
  EXPECT_EQ(Values(svg, "<polyline points="), std::vector<std::string>{"146.7,53.3 146.7,146.7 "});
  EXPECT_EQ(Count(svg, "<circle "), 1);  // where it is now
  s.waypoints = {Cell{0, 2}};
  EXPECT_EQ(Count(FrameSvg(s, FrameText{}, 300, 200).take(), "<circle "), 2);  // and its ring
  EXPECT_EQ(FrameCsv(s),
            "row,col,water,value\n0,0,0,\n0,1,1,0.5\n0,2,1,0.5\n1,0,1,1\n1,1,1,0.5\n"
            "1,2,0,\n");
  FrameText words{"mean at step 3 & on", "mean", {"SD 0.050"}};
  const std::string titled = FrameSvg(s, words, 300, 200).take();
  EXPECT_NE(titled.find(">mean at step 3 &amp; on</text>"), std::string::npos);
  EXPECT_NE(titled.find("fill=\"url(#colorbar)\""), std::string::npos);
  EXPECT_NE(titled.find(">SD 0.050</text>"), std::string::npos);
  s.values.pop_back();
  EXPECT_EQ(FrameSvg(s, FrameText{}, 300, 200).message(),
            "render: the layer does not match the grid");
}

TEST(FigureExport, TextIsEscapedForSvgAndQuotedForCsv) {
  EXPECT_EQ(SvgText("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"x\""), "\"say \"\"x\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
}

}  // namespace
}  // namespace lakewatch
