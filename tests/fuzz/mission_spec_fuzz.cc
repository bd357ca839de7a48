// The body of POST /api/v1/missions: the spec read strictly, and an uploaded map (GeoJSON
// outline or grid) checked and rasterized within its bounds.
#include "core/json_file.h"
#include "fuzz/fuzz_target.h"
#include "missions/map_upload.h"
#include "missions/mission_spec.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "body");
  if (!parsed.ok()) return 0;
  Result<MissionSpec> spec = ParseMissionSpec(parsed.value());
  if (spec.ok()) (void)ToJson(spec.value());
  const nlohmann::json& upload = spec.ok() ? spec.value().map_upload : parsed.value();
  if (upload.is_null() || !CheckMapUpload(upload).ok()) return 0;
  Result<GridMap> map = LoadMapUpload(upload, "uploaded");
  if (map.ok())
    fuzz::Require(
        static_cast<int64_t>(map.value().rows()) * map.value().cols() <= kMaxUploadedCells,
        "an uploaded map is within the cell bound");
  return 0;
}
