#include "rl/policy_library.h"

#include <algorithm>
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
  return Status::Error("no bundled policy \"" + name + "\" in " + PoliciesDirectory() +
                       " (give --policy PATH, or set LAKEWATCH_POLICIES_DIR)");
}

namespace {

// The training run's config.json beside the policy (DIR/policy.pt, DIR/best.pt) or one
// folder up (DIR/snapshots/episode_N.pt), with its path; none when there is no such file.
struct TrainingConfigFile {
  std::string path;
  nlohmann::json json;
};
Result<std::optional<TrainingConfigFile>> FindTrainingConfig(const std::string& policy_path) {
  // Absolute, so that a bare "episode_250.pt" run from its snapshots folder finds the run's
  // config one folder up.
  std::error_code absolute_error;
  const fs::path folder = fs::absolute(policy_path, absolute_error).parent_path();
  for (const fs::path& config : {folder / "config.json", folder.parent_path() / "config.json"}) {
    std::error_code ec;
    if (!fs::is_regular_file(config, ec)) continue;
    Result<nlohmann::json> read = ReadJsonFile(config.string(), "training config");
    if (!read.ok()) return read.status();
    return std::optional<TrainingConfigFile>(TrainingConfigFile{config.string(), read.take()});
  }
  return std::optional<TrainingConfigFile>();
}

}  // namespace

Result<std::optional<KnowledgeChannel>> TrainedObservationChannel(const std::string& policy_path) {
  Result<std::optional<TrainingConfigFile>> found = FindTrainingConfig(policy_path);
  if (!found.ok()) return found.status();
  if (!found.value()) return std::optional<KnowledgeChannel>();
  const nlohmann::json& j = found.value()->json;
  const nlohmann::json* channel = nullptr;
  if (j.contains("environment") && j["environment"].contains("observation") &&
      j["environment"]["observation"].contains("channel"))
    channel = &j["environment"]["observation"]["channel"];
  if (!channel) return std::optional<KnowledgeChannel>();
  if (*channel == "knowledge") return std::optional<KnowledgeChannel>(KnowledgeChannel::kKnowledge);
  if (*channel == "uncertainty")
    return std::optional<KnowledgeChannel>(KnowledgeChannel::kUncertainty);
  return Status::Error(found.value()->path + ": environment.observation.channel: " +
                       channel->dump() + " is not \"knowledge\" or \"uncertainty\"");
}

Result<int> TrainedGridViews(const std::string& policy_path) {
  Result<std::optional<TrainingConfigFile>> found = FindTrainingConfig(policy_path);
  if (!found.ok()) return found.status();
  if (!found.value() || !found.value()->json.contains("grid_views")) return 1;
  const nlohmann::json& views = found.value()->json["grid_views"];
  if (views.is_number_integer()) {
    const int k = views.get<int>();
    if (k == 1 || k == 4 || k == 8) return k;
  }
  return Status::Error(found.value()->path + ": grid_views: " + views.dump() +
                       " is not 1, 4 or 8 views of the grid");
}

}  // namespace lakewatch
