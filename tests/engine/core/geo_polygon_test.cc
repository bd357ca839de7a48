#include "core/geo_polygon.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "core/map_json.h"
#include "core/map_library.h"

namespace lakewatch {
namespace {

std::string F(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12f", v);
  return buf;
}

// A grid whose cells are 0.001 degrees of latitude tall: build the lon/lat of
// grid coordinates through the georeference itself, so the square is exact.
std::string SquareWithHole(const GeoReference& geo) {
  auto p = [&](double x, double y) {
    const LonLat q = geo.FromGrid(x, y);
    return "[" + F(q.lon) + "," + F(q.lat) + "]";
  };
  // Outer square covers cells 1..6 x 1..6; the hole covers cells 3..4 x 3..4.
  return R"({"type": "Polygon", "coordinates": [[)" + p(1, 1) + "," + p(7, 1) + "," + p(7, 7) +
         "," + p(1, 7) + "," + p(1, 1) + "],[" + p(3, 3) + "," + p(3, 5) + "," + p(5, 5) + "," +
         p(5, 3) + "," + p(3, 3) + "]]}";
}

TEST(GeoPolygon, SquareWithHoleRasterizes) {
  const GeoReference geo{-57.4, -25.2, 100.0};
  Result<std::vector<GeoPolygon>> polygons =
      ParseGeoJsonPolygons(nlohmann::json::parse(SquareWithHole(geo)), "inline");
  ASSERT_TRUE(polygons.ok()) << polygons.message();
  ASSERT_EQ(polygons.value().size(), 1u);
  EXPECT_EQ(polygons.value()[0].holes.size(), 1u);
  const std::vector<uint8_t> water = Rasterize(polygons.value(), geo, 8, 8);
  const char* expected[8] = {"........", ".######.", ".######.", ".##..##.",
                             ".##..##.", ".######.", ".######.", "........"};
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c)
      EXPECT_EQ(water[r * 8 + c], expected[r][c] == '#' ? 1 : 0) << "cell " << r << "," << c;
}

TEST(GeoPolygon, MultiPolygonAndFeatureCollection) {
  const GeoReference geo{10.0, 45.0, 50.0};
  auto p = [&](double x, double y) {
    const LonLat q = geo.FromGrid(x, y);
    return "[" + F(q.lon) + "," + F(q.lat) + "]";
  };
  auto square = [&](double x0, double y0, double x1, double y1) {
    return "[[" + p(x0, y0) + "," + p(x1, y0) + "," + p(x1, y1) + "," + p(x0, y1) + "," +
           p(x0, y0) + "]]";
  };
  const std::string text = R"({"type":"FeatureCollection","features":[{"type":"Feature",
      "properties":{},"geometry":{"type":"MultiPolygon","coordinates":[)" +
                           square(0, 0, 2, 2) + "," + square(3, 3, 4, 5) + "]}}]}";
  Result<std::vector<GeoPolygon>> polygons =
      ParseGeoJsonPolygons(nlohmann::json::parse(text), "inline");
  ASSERT_TRUE(polygons.ok()) << polygons.message();
  const std::vector<uint8_t> water = Rasterize(polygons.value(), geo, 5, 5);
  int count = 0;
  for (uint8_t w : water) count += w;
  EXPECT_EQ(count, 4 + 2);
  EXPECT_EQ(water[0 * 5 + 0], 1);
  EXPECT_EQ(water[4 * 5 + 3], 1);
  EXPECT_EQ(water[2 * 5 + 2], 0);
}

TEST(GeoPolygon, PointInRingEvenOdd) {
  const std::vector<double> xs = {0, 4, 4, 0}, ys = {0, 0, 4, 4};
  EXPECT_TRUE(PointInRing(2, 2, xs, ys));
  EXPECT_FALSE(PointInRing(5, 2, xs, ys));
  EXPECT_FALSE(PointInRing(2, -1, xs, ys));
}

TEST(GeoPolygon, BadGeometriesAreNamed) {
  struct Case {
    const char* json;
    const char* needle;
  };
  const Case cases[] = {
      {R"({"type": "Point", "coordinates": [1, 2]})", "not a Polygon or MultiPolygon"},
      {R"({"type": "Polygon", "coordinates": [[[0,0],[1,0],[0,0]]]})", "at least 4 positions"},
      {R"({"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,"x"],[0,0]]]})",
       "expected [lon, lat]"},
      {R"({"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,95],[0,0]]]})", "not a lon/lat"},
      {R"({"type": "Polygon"})", "without \"coordinates\""},
      {R"({"features": []})", "no \"type\""},
      {R"({"type": "FeatureCollection", "features": []})", "no Polygon"},
  };
  for (const Case& k : cases) {
    Result<std::vector<GeoPolygon>> r =
        ParseGeoJsonPolygons(nlohmann::json::parse(k.json), "x.geojson");
    ASSERT_FALSE(r.ok()) << k.json;
    EXPECT_NE(r.message().find(k.needle), std::string::npos) << r.message();
    EXPECT_EQ(r.message().rfind("x.geojson", 0), 0u) << r.message();
  }
}

TEST(GeoPolygon, FrameAroundLeavesTheMargin) {
  const GeoReference geo{-57.4, -25.2, 250.0};
  Result<std::vector<GeoPolygon>> polygons =
      ParseGeoJsonPolygons(nlohmann::json::parse(SquareWithHole(geo)), "inline");
  ASSERT_TRUE(polygons.ok());
  GeoReference framed;
  int rows = 0, cols = 0;
  FrameAround(polygons.value(), 250.0, 2, framed, rows, cols);
  EXPECT_EQ(rows, 6 + 4);
  EXPECT_EQ(cols, 6 + 4);
  const std::vector<uint8_t> water = Rasterize(polygons.value(), framed, rows, cols);
  for (int c = 0; c < cols; ++c) EXPECT_EQ(water[c], 0);         // first row is land
  for (int c = 0; c < cols; ++c) EXPECT_EQ(water[cols + c], 0);  // and the second
  EXPECT_EQ(water[2 * cols + 2], 1);                             // the square starts
}

// A cell of 0.001 degree at the equator (R * 0.001 * pi / 180 = 111.195 m): cell (2, 3)
// spans lon [0.003, 0.004] and, rows running south, lat [-0.003, -0.002].
TEST(GeoReference, ACellsSquareRunsCounterClockwiseFromItsSouthWestCorner) {
  const GeoReference geo{0.0, 0.0, 6371008.8 * 0.001 * M_PI / 180.0};
  const std::array<LonLat, 5> ring = geo.CellSquare({2, 3});
  const double want[5][2] = {
      {0.003, -0.003}, {0.004, -0.003}, {0.004, -0.002}, {0.003, -0.002}, {0.003, -0.003}};
  double twice_area = 0.0;
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(ring[k].lon, want[k][0], 1e-12) << k;
    EXPECT_NEAR(ring[k].lat, want[k][1], 1e-12) << k;
    if (k < 4) twice_area += ring[k].lon * ring[k + 1].lat - ring[k + 1].lon * ring[k].lat;
  }
  EXPECT_NEAR(twice_area, 2e-6, 1e-15);  // positive: counter-clockwise, one square millidegree
}

}  // namespace
}  // namespace lakewatch
