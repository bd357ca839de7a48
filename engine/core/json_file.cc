#include "core/json_file.h"

#include <fstream>
#include <sstream>

namespace lakewatch {

int JsonNestingDepth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

Result<nlohmann::json> ParseJson(std::string_view text, const std::string& what) {
  if (JsonNestingDepth(text) > kMaxJsonDepth)
    return Status::InvalidArgument(what + ": JSON nested deeper than " +
                                   std::to_string(kMaxJsonDepth) + " levels");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number beyond a double
    return Status::InvalidArgument(what + ": invalid JSON: " + e.what());
  }
}

std::optional<Cell> JsonCell(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 2) return std::nullopt;
  int v[2];
  for (int k = 0; k < 2; ++k) {
    if (!j[k].is_number_integer()) return std::nullopt;
    // Signed or unsigned, compared as what it is before any narrowing.
    if (j[k].is_number_unsigned()
            ? j[k].get<uint64_t>() > 1000000u
            : (j[k].get<int64_t>() < -1000000 || j[k].get<int64_t>() > 1000000))
      return std::nullopt;
    v[k] = static_cast<int>(j[k].get<int64_t>());
  }
  return Cell{v[0], v[1]};
}

Result<nlohmann::json> ReadJsonFile(const std::string& path, const std::string& kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot open " + kind + " file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseJson(text.str(), path);
}

}  // namespace lakewatch
