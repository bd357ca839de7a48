// Evaluations as JSON: suite and sweep files read strictly, the result document
// (`lakewatch evaluate --json`, result.json of a job) written and read back, and the
// partial result of one shard (doubles round-trip exactly).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "evaluation/evaluation.h"

namespace lakewatch {

// The "evaluation" section of a suite file: {"sds_sets": [[sd, ...], ...], "planners":
// [names], "episodes": N}; unknown keys are refused.
Status ApplyEvaluationSection(const nlohmann::json& section, EvaluationSpec& spec);

// A suite as JSON (environment keys and an optional "evaluation" section); strict.
Result<EvaluationSpec> EvaluationSuiteFromJson(nlohmann::json suite);

// A sweep file: {"base": SUITE, "grid": {"dotted.key": [values...], ...}} expands to the
// cartesian product of the grid applied over the base (keys in sorted order, the last
// varying fastest); every point's suite is read strictly.
Result<std::vector<SweepPoint>> ExpandSweep(const nlohmann::json& sweep);

// {"config", "sd_sets", "planners", "threads", "wall_seconds",
//  "results": [{"planner", "sds", "episodes", "metrics": {name: {"mean", "ci95"}}, "series",
//  "per_episode", ...}], "paired": [{"sds", "planner", "other", "metric", "episodes", "mean",
//  "ci95", "lower", "verdict"}] (paired_comparison.h; "paired_error" instead when the groups
//  cannot be paired)}
nlohmann::json ToJson(const EvaluationResult& result);
// The same document read back (no episodes: it holds none); `what` names the file.
Result<EvaluationResult> EvaluationFromJson(const nlohmann::json& document,
                                            const std::string& what);

// {"lakewatch_partial_evaluation": 1, "run": ..., "shard": {"index", "count"},
//  "sd_sets", "planners", "config", "threads", "wall_seconds", "episodes": [...]}.
nlohmann::json PartialToJson(const EvaluationResult& shard);
Result<EvaluationResult> PartialFromJson(const nlohmann::json& document, const std::string& name);

// Partial result files merged (partial_result.h's MergeShards after decoding each).
struct NamedPartial {
  std::string name;  // the file it came from, for messages
  nlohmann::json json;
};
Result<EvaluationResult> MergePartials(const std::vector<NamedPartial>& parts);

}  // namespace lakewatch
