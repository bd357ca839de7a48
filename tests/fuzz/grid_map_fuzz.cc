// Map files: a grid as text (CSV), a PGM image, a GeoJSON outline (the first byte picks
// which). A map that is accepted has its size's cells and some water.
#include "core/grid_map.h"
#include "core/map_library.h"
#include "fuzz/fuzz_target.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text = fuzz::Text(data + 1, size - 1);
  Result<GridMap> map = Status::InvalidArgument("none");
  switch (data[0] % 3) {
    case 0:
      map = ParseGridText(text, "fuzz", "fuzz.csv");
      break;
    case 1:
      map = ParsePgm(text, "fuzz", "fuzz.pgm");
      break;
    default:
      map = ParseGeoJsonMap(text, "fuzz", "fuzz.geojson", 50.0);
  }
  if (!map.ok()) return 0;
  const GridMap& m = map.value();
  fuzz::Require(m.rows() > 0 && m.cols() > 0, "an accepted map has cells");
  int water = 0;
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) water += m.IsWater({r, c}) ? 1 : 0;
  fuzz::Require(water > 0, "an accepted map has water");
  return 0;
}
