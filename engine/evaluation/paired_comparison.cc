#include "evaluation/paired_comparison.h"

namespace lakewatch {

PairedDifference PairedOf(const std::vector<double>& a, const std::vector<double>& b) {
  PairedDifference p;
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    d[i] = a[i] - b[i];
    if (d[i] < 0.0) ++p.lower;
  }
  p.episodes = static_cast<int>(d.size());
  p.difference = MeanAndCi95(d);
  if (p.difference.mean + p.difference.ci95 < 0.0)
    p.verdict = PairedVerdict::kLower;
  else if (p.difference.mean - p.difference.ci95 > 0.0)
    p.verdict = PairedVerdict::kHigher;
  return p;
}

Result<std::vector<PairedDifference>> FirstAgainstEachOther(const EvaluationResult& r) {
  std::vector<PairedDifference> out;
  if (r.planners.size() < 2) return out;
  for (const std::vector<double>& sds : r.sd_sets) {
    const GroupSummary* first = nullptr;
    for (const GroupSummary& g : r.groups)
      if (g.sds == sds && g.planner == r.planners[0]) first = &g;
    if (!first) continue;
    for (const GroupSummary& g : r.groups) {
      if (g.sds != sds || &g == first) continue;
      for (const char* metric : {"rmse_100", "wrmse_peaks_100"}) {
        const auto a = first->per_episode.find(metric);
        const auto b = g.per_episode.find(metric);
        if (a == first->per_episode.end() || b == g.per_episode.end())
          return Status::InvalidArgument("paired comparison: no per-episode " +
                                         std::string(metric) + " for " +
                                         (a == first->per_episode.end() ? first : &g)->planner);
        if (a->second.size() != b->second.size())
          return Status::InvalidArgument(
              "paired comparison: " + first->planner + " has " + std::to_string(a->second.size()) +
              " episodes of " + metric + " and " + g.planner + " " +
              std::to_string(b->second.size()) + "; pairs need the same episodes");
        PairedDifference p = PairedOf(a->second, b->second);
        p.sds = sds;
        p.planner = first->planner;
        p.other = g.planner;
        p.metric = metric;
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

const char* VerdictName(PairedVerdict verdict) {
  switch (verdict) {
    case PairedVerdict::kLower:
      return "lower";
    case PairedVerdict::kHigher:
      return "higher";
    case PairedVerdict::kUnresolved:
      return "unresolved";
  }
  return "unresolved";
}

}  // namespace lakewatch
