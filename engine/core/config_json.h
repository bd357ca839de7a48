// EnvironmentConfig as JSON: the config files under configs/ and the resolved
// configuration written beside every run and episode file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/config.h"
#include "core/status.h"

namespace lakewatch {

// Applies a JSON object on top of `config` (keys absent stay as they are).
// Rejects unknown keys and bad values, naming the key path (e.g. "gp.length_scale_init").
Status ApplyJson(const nlohmann::json& json, EnvironmentConfig& config);

// Reads a JSON file and applies it on top of `config`; the message names the file.
Status ApplyJsonFile(const std::string& path, EnvironmentConfig& config);

// The fully resolved configuration, every key present.
nlohmann::json ToJson(const EnvironmentConfig& config);

}  // namespace lakewatch
