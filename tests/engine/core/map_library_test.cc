#include "core/map_library.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/map_json.h"

namespace lakewatch {
namespace {

TEST(MapLibrary, GridTextCommaAndSpaceSeparated) {
  Result<GridMap> a = ParseGridText("0,1,1\n1,1,0\n", "a", "a.csv");
  Result<GridMap> b = ParseGridText("0 1 1\n1 1 0\n\n", "b", "b.txt");
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  EXPECT_EQ(a.value().rows(), 2);
  EXPECT_EQ(a.value().cols(), 3);
  EXPECT_EQ(a.value().water(), b.value().water());
  EXPECT_FALSE(a.value().IsWater({0, 0}));
  EXPECT_TRUE(a.value().IsWater({0, 1}));
  EXPECT_FALSE(a.value().IsWater({0, 3}));  // off the grid
  EXPECT_EQ(a.value().water_cells().size(), 4u);
}

TEST(MapLibrary, MalformedGridsNameFileAndLine) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"0,1\n1,2\n", "g.csv:2: \"2\" is not 0 or 1"},
      {"0,1,1\n1,1\n", "g.csv:2: expected 3 values, found 2"},
      {"0,x\n", "g.csv:1: \"x\" is not 0 or 1"},
      {"\n\n", "g.csv: empty grid"},
      {"0,0\n0,0\n", "g.csv: the grid has no water cell"},
  };
  for (const Case& k : cases) {
    Result<GridMap> m = ParseGridText(k.text, "g", "g.csv");
    ASSERT_FALSE(m.ok()) << k.text;
    EXPECT_EQ(m.message(), k.message);
  }
}

TEST(MapLibrary, PgmAsciiAndBinary) {
  Result<GridMap> ascii =
      ParsePgm("P2\n# a comment\n3 2\n255\n0 255 200\n10 0 255\n", "p", "p.pgm");
  ASSERT_TRUE(ascii.ok()) << ascii.message();
  EXPECT_EQ(ascii.value().rows(), 2);
  EXPECT_EQ(ascii.value().cols(), 3);
  const std::vector<uint8_t> expected = {0, 1, 1, 0, 0, 1};
  EXPECT_EQ(ascii.value().water(), expected);
  std::string binary = "P5\n3 2\n255\n";
  for (int v : {0, 255, 200, 10, 0, 255}) binary.push_back(static_cast<char>(v));
  Result<GridMap> bin = ParsePgm(binary, "p", "p.pgm");
  ASSERT_TRUE(bin.ok()) << bin.message();
  EXPECT_EQ(bin.value().water(), expected);
  EXPECT_FALSE(ParsePgm("P6\n1 1\n255\n", "p", "p.pgm").ok());
  EXPECT_EQ(ParsePgm("P5\n3 2\n255\nab", "p", "p.pgm").message(),
            "p.pgm: truncated PGM pixel data");
  // Found by fuzzing: a width that saturates strtol overflowed the size check; a pixel of
  // 2^63 - 1 overflowed its doubling.
  EXPECT_EQ(ParsePgm("P2\n18446744073709551616 3\n255\n0\n", "p", "p.pgm").message(),
            "p.pgm: bad PGM size or maximum value");
  EXPECT_EQ(ParsePgm("P2\n2 1\n255\n9223372036854775807 0\n", "p", "p.pgm").message(),
            "p.pgm: a PGM pixel is not a number from 0 to 255");
  EXPECT_FALSE(ParsePgm("P2\n2 1\n255\n256 0\n", "p", "p.pgm").ok());
}

TEST(MapLibrary, BuiltinMapsHaveTheirGridsAndDeployments) {
  Result<GridMap> ypacarai = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(ypacarai.ok()) << ypacarai.message();
  EXPECT_EQ(ypacarai.value().rows(), 58);
  EXPECT_EQ(ypacarai.value().cols(), 38);
  ASSERT_EQ(ypacarai.value().deployment_cells().size(), 4u);
  EXPECT_EQ(ypacarai.value().deployment_cells()[0], (Cell{46, 28}));
  for (const Cell& c : ypacarai.value().deployment_cells())
    EXPECT_TRUE(ypacarai.value().IsWater(c));
  ASSERT_TRUE(ypacarai.value().geo().has_value());
  EXPECT_DOUBLE_EQ(ypacarai.value().geo()->cell_size_m, 250.0);
  // The outer two rows and columns are land, so a 2-cell move never leaves the grid.
  for (int c = 0; c < 38; ++c)
    EXPECT_FALSE(ypacarai.value().IsWater({0, c}) || ypacarai.value().IsWater({1, c}));

  Result<GridMap> acoruna = LoadBuiltinMap("acoruna");
  ASSERT_TRUE(acoruna.ok()) << acoruna.message();
  EXPECT_EQ(acoruna.value().rows(), 62);
  EXPECT_EQ(acoruna.value().cols(), 46);
  EXPECT_EQ(acoruna.value().deployment_cells().size(), 4u);

  const std::vector<std::string> names = BuiltinMapNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "ypacarai"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "acoruna"), names.end());
}

TEST(MapLibrary, UnknownAndUnsafeNamesAreRefused) {
  Result<GridMap> m = LoadBuiltinMap("atlantis");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("no such built-in map"), std::string::npos);
  EXPECT_NE(m.message().find("ypacarai"), std::string::npos);
  EXPECT_FALSE(LoadBuiltinMap("../etc/passwd").ok());
  EXPECT_FALSE(LoadMapFile("/nonexistent/lake.csv").ok());
  EXPECT_EQ(
      LoadMapFile("/etc/hostname").message(),
      "/etc/hostname: unknown map format \"\" (expected .csv, .txt, .pgm, .geojson or .json)");
}

// The project's own outlines agree with the reference implementation's grids
// (test fixtures in ../shared, read in place, never copied).
TEST(MapLibrary, OutlinesMatchReferenceGrids) {
  const std::string dir = std::string(LAKEWATCH_SHARED_DIR) + "/reference/maps/";
  if (!std::filesystem::exists(dir + "ypacarai_58x38.csv")) GTEST_SKIP() << "no " << dir;
  struct Case {
    const char* name;
    const char* fixture;
    size_t reference_water;
  };
  for (const Case& k :
       {Case{"ypacarai", "ypacarai_58x38.csv", 827}, Case{"acoruna", "acoruna_62x46.csv", 1399}}) {
    Result<GridMap> ours = LoadBuiltinMap(k.name);
    Result<GridMap> ref = LoadMapFile(dir + k.fixture);
    ASSERT_TRUE(ours.ok()) << ours.message();
    ASSERT_TRUE(ref.ok()) << ref.message();
    EXPECT_EQ(ref.value().water_cells().size(), k.reference_water);
    ASSERT_EQ(ours.value().rows(), ref.value().rows());
    ASSERT_EQ(ours.value().cols(), ref.value().cols());
    const double iou = WaterIoU(ours.value(), ref.value());
    EXPECT_GE(iou, 0.9) << k.name;
    for (const Cell& c : ours.value().deployment_cells()) EXPECT_TRUE(ref.value().IsWater(c));
  }
}

TEST(MapLibrary, CellsConvertToLonLatAndBack) {
  Result<GridMap> m = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(m.ok());
  const GridMap& map = m.value();
  for (const Cell& c : map.water_cells()) {
    const std::optional<LonLat> p = map.CellCenter(c);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(map.CellAt(*p), c);
  }
  // One cell east is 250 m: at latitude -25.24 that is 250 / (6371008.8 cos(lat)) rad.
  const LonLat a = *map.CellCenter({10, 10}), b = *map.CellCenter({10, 11});
  const double metres =
      (b.lon - a.lon) * M_PI / 180 * 6371008.8 * std::cos(map.geo()->origin_lat * M_PI / 180);
  EXPECT_NEAR(metres, 250.0, 1e-6);
  EXPECT_FALSE(map.CellAt({0.0, 0.0}).has_value());
}

TEST(MapLibrary, GeoJsonWithoutGridIsFramedAtTheCellSize) {
  // A 1 km x 1 km square at the equator, rasterized at 100 m: 10 x 10 water + 2 land each side.
  const double d = 1000.0 / 6371008.8 * 180 / M_PI;
  char text[512];
  std::snprintf(
      text, sizeof text,
      R"({"type":"Polygon","coordinates":[[[0,0],[%.12f,0],[%.12f,%.12f],[0,%.12f],[0,0]]]})", d, d,
      d, d);
  Result<GridMap> m = ParseGeoJsonMap(text, "square", "square.geojson", 100.0);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m.value().rows(), 14);
  EXPECT_EQ(m.value().cols(), 14);
  EXPECT_EQ(m.value().water_cells().size(), 100u);
  EXPECT_FALSE(ParseGeoJsonMap("{nope", "x", "x.geojson").ok());
  EXPECT_NE(
      ParseGeoJsonMap(text, "square", "square.geojson", 5000.0).message().find("covers no cell"),
      std::string::npos);
}

TEST(MapLibrary, MapJsonCarriesGridAndGeoreference) {
  Result<GridMap> m = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(m.ok());
  const nlohmann::json j = MapToJson(m.value());
  EXPECT_EQ(j["rows"], 58);
  EXPECT_EQ(j["grid"].size(), 58u);
  EXPECT_EQ(j["grid"][0].size(), 38u);
  EXPECT_EQ(j["georeference"]["cell_size_m"], 250.0);
  EXPECT_EQ(j["deployment_cells"][0][0], 46);
}

}  // namespace
}  // namespace lakewatch
