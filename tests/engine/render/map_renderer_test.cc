#include "render/map_renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "render/offscreen_context.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

MapSnapshot Tiny() {
  const GridMap map = testing::AsciiMap(R"(
    ##########
    #~~~~~~~~#
    #~~~~~~~~#
    #~~~~~~~~#
    #~~~~~~~~#
    ##########)");
  MapSnapshot s;
  s.rows = map.rows();
  s.cols = map.cols();
  s.water = map.water();
  s.values.assign(map.size(), 0.0);
  for (int i = 0; i < map.size(); ++i) s.values[i] = (i % map.cols()) / 9.0;  // by column
  return s;
}

TEST(MapRenderer, LandWaterAndColormapAtCellCentres) {
  OffscreenContext* context = OffscreenContext::ForThisThread().value();
  const MapSnapshot s = Tiny();
  const Image img = RenderMap(*context, s, 200, 120).take();  // 20 px cells
  ASSERT_EQ(img.width, 200);
  ASSERT_EQ(img.height, 120);
  const MapLayout l = LayoutFor(s.rows, s.cols, 200, 120);
  EXPECT_DOUBLE_EQ(l.cell, 20.0);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const Rgb got = img.at(static_cast<int>(l.x(c)), static_cast<int>(l.y(r)));
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      const Rgb want = s.water[i] ? Colormap::Contamination()(s.values[i]) : kLandColour;
      EXPECT_EQ(got, want) << r << "," << c;
    }
  // The same context is reused, never one per frame.
  EXPECT_EQ(OffscreenContext::ForThisThread().value(), context);
}

TEST(MapRenderer, TrajectoryPixelsLieOnTheirCells) {
  MapSnapshot s = Tiny();
  s.values.clear();  // water only: one colour
  s.trajectories = {{{1, 1}, {1, 3}, {3, 3}}};
  s.sds = {0.01};
  const Image img = RenderMap(*OffscreenContext::ForThisThread().value(), s, 200, 120).take();
  const MapLayout l = LayoutFor(s.rows, s.cols, 200, 120);
  const Rgb agent = AgentColour(0, 1), water = Colormap::Contamination()(0.0);
  // Along the path (between (1,1) and (1,3)) the line's colour; off it the water's.
  EXPECT_EQ(img.at(static_cast<int>(l.x(2)), static_cast<int>(l.y(1))), agent);
  EXPECT_EQ(img.at(static_cast<int>(l.x(3)), static_cast<int>(l.y(2))), agent);
  EXPECT_EQ(img.at(static_cast<int>(l.x(6)), static_cast<int>(l.y(3))), water);
  EXPECT_EQ(img.at(static_cast<int>(l.x(1)), static_cast<int>(l.y(4))), water);
}

// A next waypoint (field mode): a ring of radius 0.8 cell around its cell, joined to the
// current cell by a line; its centre stays the map's colour.
TEST(MapRenderer, WaypointIsARingJoinedToTheCurrentCell) {
  MapSnapshot s = Tiny();
  s.values.clear();
  s.trajectories = {{{1, 1}, {2, 2}}};
  s.sds = {0.01};
  const MapLayout l = LayoutFor(s.rows, s.cols, 200, 120);  // 20 px cells
  const Rgb agent = AgentColour(0, 1), water = Colormap::Contamination()(0.0);
  OffscreenContext* context = OffscreenContext::ForThisThread().value();
  const Image without = RenderMap(*context, s, 200, 120).take();
  s.waypoints = {Cell{2, 6}};
  const Image with = RenderMap(*context, s, 200, 120).take();
  const int cx = static_cast<int>(l.x(6)), cy = static_cast<int>(l.y(2));
  // On the ring (16 px right of the centre) and on the line (between cols 2 and 6).
  EXPECT_EQ(with.at(cx + 16, cy), agent);
  EXPECT_EQ(with.at(static_cast<int>(l.x(4)), cy), agent);
  EXPECT_EQ(with.at(cx, cy - 16), agent);
  EXPECT_EQ(with.at(cx, cy + 8), water);  // inside the ring, off the line
  EXPECT_EQ(without.at(cx + 16, cy), water);
  EXPECT_EQ(without.at(static_cast<int>(l.x(4)), cy), water);
}

TEST(MapRenderer, PngRoundTripAndThreads) {
  const MapSnapshot s = Tiny();
  const Image img = RenderMap(*OffscreenContext::ForThisThread().value(), s, 100, 60).take();
  const std::string png = EncodePng(img).take();
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const Image back = DecodePng(png).take();
  EXPECT_EQ(back.rgb, img.rgb);
  // Two threads, two contexts, the same picture.
  Image other;
  std::thread t(
      [&] { other = RenderMap(*OffscreenContext::ForThisThread().value(), s, 100, 60).take(); });
  t.join();
  EXPECT_EQ(other.rgb, img.rgb);
  EXPECT_FALSE(DecodePng("not a png").ok());
  EXPECT_FALSE(OffscreenContext::ForThisThread().value()->Bind(0, 10).ok());
}

TEST(MapRenderer, FrameHasTitleColorbarAndLegend) {
  MapSnapshot s = Tiny();
  s.trajectories = {{{1, 1}, {1, 3}}, {{4, 8}, {2, 8}}};
  s.sds = {0.2, 0.01};  // agent 1 has the better sensor: darkest colour
  FrameText text{"tiny | random | step 1 | RMSE 0.1234", "GP mean", {"SD 0.200", "SD 0.010"}};
  const int w = 400, h = 360;
  const Image img = RenderFrame(*OffscreenContext::ForThisThread().value(), s, text, w, h).take();
  const FrameLayout f = LayoutFrame(s, text, w, h);
  // The title band holds dark text pixels; a plain band would be all background.
  int ink = 0;
  for (int y = 0; y < static_cast<int>(f.title_height); ++y)
    for (int x = 0; x < w; ++x) ink += img.at(x, y).r < 128;
  EXPECT_GT(ink, 50);
  // The colorbar: value 1 near its top, 0 near its bottom, in the colormap's colours.
  const int bar_x = static_cast<int>(f.colorbar_left + 0.4 * 12 + 5);
  const Colormap& cm = Colormap::Contamination();
  auto close = [](Rgb a, Rgb b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) <= 12;
  };
  EXPECT_TRUE(close(img.at(bar_x, static_cast<int>(f.bar_top) + 1), cm(1.0)));
  EXPECT_TRUE(close(img.at(bar_x, static_cast<int>(f.bar_bottom) - 2), cm(0.0)));
  EXPECT_TRUE(close(img.at(bar_x, static_cast<int>((f.bar_top + f.bar_bottom) / 2)), cm(0.5)));
  // The legend's first swatch is agent 0's colour (rank 1 of 2: the lighter one).
  bool found = false;
  for (int y = h - static_cast<int>(f.legend_height); y < h && !found; ++y)
    for (int x = 0; x < 40 && !found; ++x) found = img.at(x, y) == AgentColour(1, 2);
  EXPECT_TRUE(found);
  // The map sits in its rectangle: a land corner cell in the land colour.
  EXPECT_EQ(img.at(static_cast<int>(f.map.x(0)), static_cast<int>(f.map.y(0))), kLandColour);
}

TEST(MapRenderer, FittedTextSizeShrinksOnlyWhatWouldNotFit) {
  EXPECT_EQ(FittedTextSize(12, 30.0, 40.0), 12);   // fits: unchanged
  EXPECT_EQ(FittedTextSize(12, 60.0, 40.0), 8);    // 12 * 40 / 60
  EXPECT_EQ(FittedTextSize(10, 100.0, 79.0), 7);   // floor(7.9)
  EXPECT_EQ(FittedTextSize(12, 1000.0, 10.0), 6);  // never below 6 px
}

// At the dashboard's frame size a long colorbar label and a fleet of four's legend are
// whole: no ink in the last columns, where a cut text would run off the frame.
TEST(MapRenderer, ColorbarLabelAndLegendAreNeverCut) {
  MapSnapshot s = Tiny();
  s.trajectories = {{{1, 1}}, {{1, 2}}, {{1, 3}}, {{1, 4}}};
  s.sds = {0.007, 0.02, 0.056, 0.091};
  FrameText text{"tiny | lawnmower | step 3",
                 "ground truth",
                 {"SD 0.007", "SD 0.020", "SD 0.056", "SD 0.091"}};
  const int w = 285, h = 435;
  const Image img = RenderFrame(*OffscreenContext::ForThisThread().value(), s, text, w, h).take();
  int edge_ink = 0;
  for (int y = 0; y < h; ++y)
    for (int x = w - 3; x < w; ++x) edge_ink += img.at(x, y).r < 160 && img.at(x, y).g < 160;
  EXPECT_EQ(edge_ink, 0);
}

// A thread that drew a large frame gives its buffers back (its context made anew); the next
// frame, text included, draws as before.
TEST(MapRenderer, ALargeFramesBuffersAreGivenBackAndTheNextFrameStillHasItsText) {
  MapSnapshot s = Tiny();
  FrameText text{"tiny | random | step 1 | RMSE 0.1234", "GP mean", {}};
  OffscreenContext& context = *OffscreenContext::ForThisThread().value();
  ASSERT_TRUE(RenderFrame(context, s, text, 400, 360).ok());  // fonts made in this context
  ASSERT_TRUE(RenderFrame(context, s, text, 3000, 3000).ok());
  EXPECT_GE(context.target_bytes(), size_t{3000} * 3000 * 4);
  const uint64_t before = OffscreenContext::ThisThreadsGeneration();
  context.ReleaseIfLarger(size_t{16} << 20);
  EXPECT_EQ(context.target_bytes(), 0u);
  EXPECT_EQ(OffscreenContext::ThisThreadsGeneration(), before + 1);
  context.ReleaseIfLarger(size_t{16} << 20);  // nothing large left: nothing done
  EXPECT_EQ(OffscreenContext::ThisThreadsGeneration(), before + 1);
  const Image img = RenderFrame(context, s, text, 400, 360).take();
  const FrameLayout f = LayoutFrame(s, text, 400, 360);
  int ink = 0;
  for (int y = 0; y < static_cast<int>(f.title_height); ++y)
    for (int x = 0; x < 400; ++x) ink += img.at(x, y).r < 128;
  EXPECT_GT(ink, 50);  // the title, drawn with fonts made anew in the new context
}

// Golden image: a frame compared with tests/engine/render/golden_frame.png within a
// tolerance (another llvmpipe build may round a few edge pixels differently). To
// regenerate after a deliberate change: LAKEWATCH_UPDATE_GOLDEN=1, then commit the PNG.
TEST(MapRenderer, GoldenImageWithinTolerance) {
  MapSnapshot s = Tiny();
  s.trajectories = {{{1, 1}, {1, 3}, {3, 3}}};
  s.sds = {0.01};
  FrameText text{"golden | step 2", "GP mean", {"SD 0.010"}};
  const Image img =
      RenderFrame(*OffscreenContext::ForThisThread().value(), s, text, 300, 200).take();
  const std::string path =
      std::string(LAKEWATCH_SOURCE_DIR) + "/tests/engine/render/golden_frame.png";
  if (std::getenv("LAKEWATCH_UPDATE_GOLDEN")) {
    ASSERT_TRUE(WriteFileAtomically(path, EncodePng(img).take()).ok());
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const Result<Image> golden = DecodePng(bytes.str());
  ASSERT_TRUE(golden.ok()) << path;
  ASSERT_EQ(golden.value().width, img.width);
  ASSERT_EQ(golden.value().height, img.height);
  size_t differing = 0;
  for (size_t i = 0; i < img.rgb.size(); ++i)
    differing += std::abs(img.rgb[i] - golden.value().rgb[i]) > 16;
  EXPECT_LE(differing, img.rgb.size() / 200) << "more than 0.5% of channels differ";
}

}  // namespace
}  // namespace lakewatch
