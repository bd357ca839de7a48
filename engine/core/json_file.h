// Reading JSON with the project's error messages: "PATH: cannot open KIND file" and
// "PATH: invalid JSON: ...". Every command, loader and HTTP body goes through ParseJson,
// which refuses nesting deeper than kMaxJsonDepth before the parser sees the text:
// values nested 100 000 deep parse, then overflow the stack in the recursive copy and
// dump that follow.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/cell.h"
#include "core/status.h"

namespace lakewatch {

// Deeper than anything Lakewatch reads (a GeoJSON MultiPolygon in a request is 6 deep).
inline constexpr int kMaxJsonDepth = 64;

// The deepest nesting of arrays and objects in `text` (brackets inside strings do not
// count), stopping early once it passes `limit`.
int JsonNestingDepth(std::string_view text, int limit = kMaxJsonDepth);

// `what` names the source in messages ("body", a path, ...): "WHAT: invalid JSON: ...",
// "WHAT: JSON nested deeper than 64 levels".
Result<nlohmann::json> ParseJson(std::string_view text, const std::string& what);

// A cell [row, col] of two integers, each in [-1e6, 1e6] (checked before narrowing, so that
// 4294967299 is refused, never read as row 3); nullopt otherwise. Whether it lies on a map
// is the caller's check.
std::optional<Cell> JsonCell(const nlohmann::json& j);

// `kind` names the file in the message, e.g. "config", "episode", "evaluation".
Result<nlohmann::json> ReadJsonFile(const std::string& path, const std::string& kind);

}  // namespace lakewatch
