#include "core/json_file.h"

#include <fstream>

namespace lakewatch {

Result<nlohmann::json> ReadJsonFile(const std::string& path, const std::string& kind) {
  std::ifstream in(path);
  if (!in) return Status::Error(path + ": cannot open " + kind + " file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    return Status::Error(path + ": invalid JSON: " + e.what());
  }
}

}  // namespace lakewatch
