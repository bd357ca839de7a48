// Planners compared episode by episode. Within a fleet every planner meets the same
// ground truths and deployments (evaluation.h), so the difference on episode i,
//   d_i = x_i(first planner) - x_i(other planner),
// cancels what the episode itself makes hard or easy. Its mean's CI95 = 1.96 sd(d) / sqrt(n)
// is the one to read when asking whether one planner maps better than another: the
// groups' own CIs side by side are wider by how much their errors move together.
#pragma once

#include <string>
#include <vector>

#include "core/metrics.h"
#include "evaluation/evaluation.h"

namespace lakewatch {

enum class PairedVerdict {
  kLower,       // mean + CI95 < 0: the first planner's error is lower
  kHigher,      // mean - CI95 > 0: it is higher
  kUnresolved,  // the CI holds 0: these episodes cannot tell the planners apart
};

struct PairedDifference {
  std::vector<double> sds;  // the fleet
  std::string planner;      // the run's first planner
  std::string other;
  std::string metric;  // "rmse_100" or "wrmse_peaks_100"
  int episodes = 0;
  MeanCi difference;  // of x(planner) - x(other): negative when `planner` maps better
  int lower = 0;      // episodes where x(planner) < x(other)
  PairedVerdict verdict = PairedVerdict::kUnresolved;
};

// The first planner against each other planner, per fleet, on RMSE_100 and weighted peak
// RMSE_100 (GroupSummary::per_episode, which keeps episodes in order). Empty with one
// planner. Fails when two groups of a fleet hold different numbers of episodes.
Result<std::vector<PairedDifference>> FirstAgainstEachOther(const EvaluationResult& result);

// d = a - b, element by element (a and b of equal length): mean, CI95, the count below 0
// and the verdict.
PairedDifference PairedOf(const std::vector<double>& a, const std::vector<double>& b);

const char* VerdictName(PairedVerdict verdict);  // "lower", "higher", "unresolved"

}  // namespace lakewatch
