// The trained policies that ship with Lakewatch: one folder per policy under
// PoliciesDirectory(), each with policy.pt (the network), config.json (its
// training config), log.csv and eval.csv (its training), as `lakewatch train`
// writes them. "ddqn" without a --policy uses the bundled one.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/status.h"

namespace lakewatch {

// $LAKEWATCH_POLICIES_DIR if set, else the compiled-in folder (the repository's policies/).
std::string PoliciesDirectory();

// The policy "ddqn" means when no file is named: the map-agnostic network trained across
// lakes, which plans on every built-in map, any --map-file and uploaded field maps.
inline constexpr const char* kBundledPolicy = "ddqn-any-lake";

struct PolicyInfo {
  std::string name;         // the folder's name
  std::string policy_path;  // its policy.pt
  std::string folder;
};

// The policies found (folders holding a policy.pt), sorted by name.
std::vector<PolicyInfo> ListPolicies();

// The policy file of a bundled policy by name; the error names what is missing.
Result<std::string> BundledPolicyPath(const std::string& name = kBundledPolicy);

// What a policy's training run says about how it reads the lake, from the run's config.json
// beside it (DIR/policy.pt, DIR/best.pt) or one folder up (DIR/snapshots/episode_N.pt).
struct TrainedSettings {
  // The observation it was trained on; none when there is no such file or it names none. A
  // network fed another channel than its own plans blind.
  std::optional<KnowledgeChannel> channel;
  // The views of the grid it was trained through (grid_views; 1 when there is none): the views
  // it plans through unless told otherwise, since a network taught Q(o, a) = Q(g o, g a)
  // plans better through those views, one taught on o alone worse.
  int grid_views = 1;
};
// The settings of the policy at `policy_path`; a value other than those above is refused,
// naming the file and the key.
Result<TrainedSettings> ReadTrainedSettings(const std::string& policy_path);

}  // namespace lakewatch
