#include "rl/policy_library.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "core/json_file.h"

#ifndef LAKEWATCH_DEFAULT_POLICIES_DIR
#define LAKEWATCH_DEFAULT_POLICIES_DIR "policies"
#endif

namespace lakewatch {

namespace fs = std::filesystem;

std::string PoliciesDirectory() {
  if (const char* env = std::getenv("LAKEWATCH_POLICIES_DIR"); env && *env) return env;
  return LAKEWATCH_DEFAULT_POLICIES_DIR;
}

std::vector<PolicyInfo> ListPolicies() {
  std::vector<PolicyInfo> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(PoliciesDirectory(), ec)) {
    const fs::path file = entry.path() / "policy.pt";
    if (entry.is_directory() && fs::is_regular_file(file))
      out.push_back({entry.path().filename().string(), file.string(), entry.path().string()});
  }
  std::sort(out.begin(), out.end(),
            [](const PolicyInfo& a, const PolicyInfo& b) { return a.name < b.name; });
  return out;
}

Result<std::string> BundledPolicyPath(const std::string& name) {
  for (const PolicyInfo& p : ListPolicies())
    if (p.name == name) return p.policy_path;
  return Status::InvalidArgument("no bundled policy \"" + name + "\" in " + PoliciesDirectory() +
                                 " (give --policy PATH, or set LAKEWATCH_POLICIES_DIR)");
}

Result<TrainedSettings> ReadTrainedSettings(const std::string& policy_path) {
  // Absolute, so that a bare "episode_250.pt" run from its snapshots folder finds the run's
  // config one folder up.
  std::error_code absolute_error;
  const fs::path folder = fs::absolute(policy_path, absolute_error).parent_path();
  fs::path file;
  for (const fs::path& candidate : {folder / "config.json", folder.parent_path() / "config.json"}) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) {
      file = candidate;
      break;
    }
  }
  TrainedSettings settings;
  if (file.empty()) return settings;
  Result<nlohmann::json> read = ReadJsonFile(file.string(), "training config");
  if (!read.ok()) return read.status();
  const nlohmann::json& j = read.value();
  if (!j.is_object())
    return Status::InvalidArgument(file.string() + ": a training config is a JSON object");

  nlohmann::json channel;
  if (j.contains("environment") && j["environment"].is_object() &&
      j["environment"].contains("observation") && j["environment"]["observation"].is_object())
    channel = j["environment"]["observation"].value("channel", nlohmann::json());
  if (channel == "knowledge") {
    settings.channel = KnowledgeChannel::kKnowledge;
  } else if (channel == "uncertainty") {
    settings.channel = KnowledgeChannel::kUncertainty;
  } else if (!channel.is_null()) {
    return Status::InvalidArgument(file.string() + ": environment.observation.channel: " +
                                   channel.dump() + " is not \"knowledge\" or \"uncertainty\"");
  }

  if (j.contains("grid_views")) {
    const nlohmann::json& views = j["grid_views"];
    const int64_t k = views.is_number_integer() ? views.get<int64_t>() : 0;
    if (k != 1 && k != 4 && k != 8)
      return Status::InvalidArgument(file.string() + ": grid_views: " + views.dump() +
                                     " is not 1, 4 or 8 views of the grid");
    settings.grid_views = static_cast<int>(k);
  }
  return settings;
}

}  // namespace lakewatch
