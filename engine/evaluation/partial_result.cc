#include "evaluation/partial_result.h"

#include <algorithm>
#include <map>
#include <tuple>

namespace lakewatch {

Result<EvaluationResult> MergeShards(const std::vector<NamedShard>& parts) {
  if (parts.empty()) return Status::InvalidArgument("merge: no partial results given");
  EvaluationResult merged;
  int count = 0;
  std::map<int, std::string> seen;  // shard index -> the file that holds it
  for (const NamedShard& p : parts) {
    const EvaluationResult& j = p.result;
    const int index = j.shard_index;
    const int n = j.shard_count;
    if (seen.empty()) {
      count = n;
      merged.run = j.run;
      merged.config = j.config;
      merged.sd_sets = j.sd_sets;
      merged.planners = j.planners;
      merged.threads = 0;
    } else if (n != count) {
      return Status::InvalidArgument(p.name + ": shard " + std::to_string(index) + " of " +
                                     std::to_string(n) + ", but " + seen.begin()->second +
                                     " is of " + std::to_string(count));
    } else if (!SameRun(j.run, merged.run)) {
      return Status::InvalidArgument(p.name + ": a part of another run than " +
                                     seen.begin()->second +
                                     " (config, map, fleets, planners or episodes differ)");
    }
    if (index < 0 || index >= count)
      return Status::InvalidArgument(p.name + ": shard index " + std::to_string(index) +
                                     " is outside [0, " + std::to_string(count - 1) + "]");
    if (seen.count(index))
      return Status::InvalidArgument("merge: shard " + std::to_string(index) + " of " +
                                     std::to_string(count) + " is given twice: " + seen[index] +
                                     " and " + p.name);
    seen[index] = p.name;
    merged.threads += j.threads;
    merged.wall_seconds = std::max(merged.wall_seconds, j.wall_seconds);
    merged.episodes.insert(merged.episodes.end(), j.episodes.begin(), j.episodes.end());
  }
  std::string missing;
  for (int i = 0; i < count; ++i)
    if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  if (!missing.empty())
    return Status::InvalidArgument("merge: missing shard(s) " + missing + " of " +
                                   std::to_string(count));
  std::sort(merged.episodes.begin(), merged.episodes.end(),
            [](const EpisodeOutcome& a, const EpisodeOutcome& b) {
              return std::tie(a.set, a.planner, a.episode) < std::tie(b.set, b.planner, b.episode);
            });
  // The groups, recomputed from the per-episode values as the unsharded run does.
  const EnvironmentConfig& config = merged.config;
  const int episodes = merged.run.episodes;
  const size_t planners = merged.planners.size();
  if (merged.episodes.size() != merged.sd_sets.size() * planners * episodes)
    return Status::InvalidArgument(
        "merge: the parts hold " + std::to_string(merged.episodes.size()) +
        " episodes, the run has " + std::to_string(merged.sd_sets.size() * planners * episodes));
  for (size_t g = 0; g < merged.sd_sets.size() * planners; ++g) {
    std::vector<const EpisodeOutcome*> members;
    for (int k = 0; k < episodes; ++k) members.push_back(&merged.episodes[g * episodes + k]);
    merged.groups.push_back(Summarize(merged.planners[g % planners], merged.sd_sets[g / planners],
                                      members, config.max_steps()));
  }
  return merged;
}

}  // namespace lakewatch
