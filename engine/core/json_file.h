// Reading a JSON file with the project's two error messages: "PATH: cannot open
// KIND file" and "PATH: invalid JSON: ...". Every command and loader uses it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"

namespace lakewatch {

// `kind` names the file in the message, e.g. "config", "episode", "evaluation".
Result<nlohmann::json> ReadJsonFile(const std::string& path, const std::string& kind);

}  // namespace lakewatch
