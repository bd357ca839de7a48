// The field link's settings and state as the API reads and writes them (docs/field-link.md).
#pragma once

#include <nlohmann/json.hpp>

#include "core/status.h"
#include "link/field_link.h"

namespace lakewatch {

// {vehicles: [{name, endpoint, sensor}], horizon, replan_s, lost_after_s, on_link_loss,
//  timeout_s, retries}: every key checked, an unknown one refused by name.
Result<LinkSettings> LinkSettingsFromJson(const nlohmann::json& body);
nlohmann::json ToJson(const LinkSettings& settings);
nlohmann::json ToJson(const FieldLinkView& view);
// A boat's readings as POST .../readings takes them, appended to `out`, in the boat's own
// time order (reordered packets would be refused as older).
void AppendReadings(const std::string& vehicle, std::vector<LinkReading> readings,
                    nlohmann::json* out);

}  // namespace lakewatch
