#include "cli/planner_flags.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "planners/planner_factory.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"
#include "rl/training_sweep.h"

namespace lakewatch {

void AddPolicyFlags(FlagSet& flags) {
  flags.Add("policy", "PATH",
            "ddqn: network from lakewatch train (default: the bundled ddqn-any-lake, any map)");
  flags.Add("epsilon", "E", "ddqn: probability of a random fleet step (the reference used 0.05)",
            "0");
  flags.Add("symmetries", "K",
            "ddqn: average the network's Q values over K views of the grid: 1 (the grid as it "
            "is), 4 (the mirrors and the half turn) or 8 (also the transposes; map-agnostic "
            "networks); default: the views it was trained through (grid_views of its "
            "config.json, else 1)");
}

Result<std::optional<int>> SymmetriesFromFlags(const FlagSet& flags) {
  if (!flags.Has("symmetries")) return std::optional<int>();
  Result<int64_t> k = flags.GetInt("symmetries", 1, 8);
  if (!k.ok()) return k.status();
  if (k.value() != 1 && k.value() != 4 && k.value() != 8)
    return Status::InvalidArgument("--symmetries: expected 1, 4 or 8, got " +
                                   std::to_string(k.value()));
  return std::optional<int>(static_cast<int>(k.value()));
}

void AddPoliciesFlag(FlagSet& flags) {
  flags.Add("policies", "A,B,...",
            "compare several networks in one table, each as planner ddqn:LABEL (policy files, "
            "A+B for an ensemble whose Q values are the networks' mean, or a training sweep's "
            "folder for every point's policy)");
}

Result<std::vector<NamedPolicy>> PoliciesFromFlags(const FlagSet& flags) {
  namespace fs = std::filesystem;
  // Each entry: one policy file, a sweep's folder (each point's policy), or files joined by
  // '+', one ensemble.
  std::vector<std::vector<std::string>> entries;
  std::stringstream list(flags.Get("policies"));
  for (std::string entry; std::getline(list, entry, ',');) {
    if (entry.empty()) continue;
    if (entry.find('+') == std::string::npos && fs::is_directory(entry)) {
      Result<std::vector<std::string>> points = PoliciesInSweepDir(entry);
      if (!points.ok()) return points.status().WithContext("--policies");
      for (const std::string& point : points.value()) entries.push_back({point});
      continue;
    }
    std::vector<std::string> members;
    std::stringstream parts(entry);
    for (std::string member; std::getline(parts, member, '+');) {
      if (member.empty() || !fs::is_regular_file(member))
        return Status::InvalidArgument("--policies: " + (member.empty() ? entry : member) +
                                       ": no such file");
      members.push_back(member);
    }
    entries.push_back(members);
  }
  if (entries.empty())
    return Status::InvalidArgument(
        "--policies: expected policy files, A+B ensembles or a sweep folder");
  std::vector<NamedPolicy> named;
  for (const std::vector<std::string>& members : entries) {
    std::string label;
    for (const std::string& member : members) {
      const fs::path p(member);
      if (!label.empty()) label += "+";
      label +=
          p.stem().string() == "policy" ? p.parent_path().filename().string() : p.stem().string();
    }
    std::string planner = "ddqn:" + label;
    for (int k = 2; std::any_of(named.begin(), named.end(),
                                [&](const NamedPolicy& n) { return n.planner == planner; });
         ++k)
      planner = "ddqn:" + label + "#" + std::to_string(k);
    named.push_back({planner, members});
  }
  return named;
}

Result<PlannerMaker> PlannerMakerFromFlags(const FlagSet& flags, const GridMap& map,
                                           bool needs_ddqn) {
  std::shared_ptr<DdqnLearner> learner;
  double epsilon = 0.0;
  int symmetries = 1;
  if (needs_ddqn) {
    std::string path = flags.Get("policy");
    if (!flags.Has("policy")) {
      Result<std::string> bundled = BundledPolicyPath();
      if (!bundled.ok()) return Status::InvalidArgument("planner ddqn: " + bundled.message());
      path = bundled.value();
    }
    Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, map);
    if (!loaded.ok()) return loaded.status();
    ConfigureTorchForCpu();
    learner = std::shared_ptr<DdqnLearner>(loaded.take());
    Result<double> e = flags.GetDouble("epsilon", 0.0, 1.0);
    if (!e.ok()) return e.status();
    epsilon = e.value();
    Result<std::optional<int>> k = SymmetriesFromFlags(flags);
    if (!k.ok()) return k.status();
    symmetries = k.value().value_or(learner->trained_views());
    LW_RETURN_IF_ERROR(SymmetriesFit(symmetries, *learner, path));
  }
  return PlannerMaker(PlannersWithDdqn(learner, epsilon, symmetries));
}

}  // namespace lakewatch
