// An evaluation's results as people and programs read them: Table-4-style
// markdown and per-step CSV (the JSON document: evaluation_json.h).
#pragma once

#include <string>

#include "evaluation/evaluation.h"

namespace lakewatch {

// Two markdown tables, one row per (fleet, planner): RMSE and weighted peak RMSE at
// 33/66/100% with CI95, R^2 at 100% and cumulative RMSE; then the same in true MSE.
std::string MarkdownTables(const EvaluationResult& result);

// One row per planner, fleet, episode and step.
std::string PerStepCsv(const EvaluationResult& result);

}  // namespace lakewatch
