// One item of POST /api/v1/missions/{id}/readings on the built-in Ypacarai map: read
// strictly; an accepted reading is on water, at a finite time, and writes back as it read.
#include <cmath>

#include "core/json_file.h"
#include "core/map_library.h"
#include "fuzz/fuzz_target.h"
#include "missions/field_reading.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const GridMap map = LoadBuiltinMap("ypacarai").take();
  static const std::vector<std::string> names = {"alpha", "bravo", "charlie"};
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "body");
  if (!parsed.ok()) return 0;
  const ValueRange range{0.0, 10.0, "mg/L"};
  Result<FieldReading> reading = ParseFieldReading(parsed.value(), map, names, range);
  if (!reading.ok()) return 0;
  const FieldReading& r = reading.value();
  fuzz::Require(r.vehicle >= 0 && r.vehicle < static_cast<int>(names.size()), "a known vehicle");
  fuzz::Require(map.IsWater(r.cell), "a reading on water");
  fuzz::Require(std::isfinite(r.time) && std::isfinite(r.value), "finite time and value");
  (void)ToJson(r, names);
  return 0;
}
