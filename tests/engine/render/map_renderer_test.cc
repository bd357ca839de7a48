#include "render/map_renderer.h"

#include <gtest/gtest.h>

#include <thread>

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

}  // namespace
}  // namespace lakewatch
