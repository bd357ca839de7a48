#include <string>
#include <utility>

#include "core/json_reader.h"
#include "core/sweep_grid_json.h"

namespace lakewatch {

Result<std::vector<GridPoint>> ExpandGrid(const nlohmann::json& sweep, const std::string& what) {
  if (!sweep.is_object() || !sweep.contains("base") || !sweep.contains("grid") ||
      !sweep["base"].is_object() || !sweep["grid"].is_object())
    return Status::InvalidArgument("sweep: expected {\"base\": " + what +
                                   ", \"grid\": {\"key\": [values]}}");
  LW_RETURN_IF_ERROR(JsonReader(sweep, "sweep").OnlyKeys({"base", "grid"}));
  std::vector<GridPoint> points = {{{}, sweep["base"]}};
  for (auto it = sweep["grid"].begin(); it != sweep["grid"].end(); ++it) {
    if (!it.value().is_array() || it.value().empty())
      return Status::InvalidArgument("sweep.grid." + it.key() +
                                     ": expected a non-empty list of values");
    std::vector<GridPoint> next;
    for (const GridPoint& p : points)
      for (const nlohmann::json& v : it.value()) {
        GridPoint q = p;
        q.settings.push_back({it.key(), v.dump()});
        nlohmann::json* at = &q.document;
        std::string key = it.key();
        for (size_t dot; (dot = key.find('.')) != std::string::npos; key = key.substr(dot + 1)) {
          at = &(*at)[key.substr(0, dot)];
          if (!at->is_object() && !at->is_null())
            return Status::InvalidArgument("sweep.grid." + it.key() + ": " + key.substr(0, dot) +
                                           " is not an object in the base");
        }
        (*at)[key] = v;
        next.push_back(std::move(q));
      }
    points = std::move(next);
    if (points.size() > 10000) return Status::InvalidArgument("sweep: more than 10000 points");
  }
  return points;
}

std::string SettingsText(const GridSettings& settings) {
  std::string text = "{";
  for (const GridSetting& s : settings)
    text += (text.size() > 1 ? "," : "") + nlohmann::json(s.key).dump() + ":" + s.value;
  return text + "}";
}

nlohmann::json SettingsToJson(const GridSettings& settings) {
  nlohmann::json values = nlohmann::json::object();
  for (const GridSetting& s : settings) values[s.key] = nlohmann::json::parse(s.value);
  return values;
}

}  // namespace lakewatch
