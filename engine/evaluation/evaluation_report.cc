#include "evaluation/evaluation_report.h"

#include <cstdio>
#include <sstream>

#include "evaluation/paired_comparison.h"

namespace lakewatch {

namespace {

std::string Fixed(double v, int digits = 4) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string SdsText(const std::vector<double>& sds) {
  std::string s = "[";
  for (size_t i = 0; i < sds.size(); ++i) s += (i ? ", " : "") + Fixed(sds[i], 3);
  return s + "]";
}

std::string Table(const EvaluationResult& r, const std::string& err, const std::string& peaks,
                  const std::string& label, const std::string& peak_label,
                  const std::string& cumulative, const std::string& cumulative_label) {
  std::ostringstream out;
  out << "| Agents | Planner";
  for (const char* f : {"33%", "66%", "100%"}) out << " | " << label << " " << f << " | CI 95%";
  for (const char* f : {"33%", "66%", "100%"})
    out << " | " << peak_label << " " << f << " | CI 95%";
  out << " | R² 100% | " << cumulative_label << " |\n|---|---";
  for (int i = 0; i < 12; ++i) out << "|---:";
  out << "|---:|---:|\n";
  for (const GroupSummary& g : r.groups) {
    out << "| " << SdsText(g.sds) << " | " << g.planner;
    for (const std::string& name : {err, peaks})
      for (const char* f : {"_33", "_66", "_100"}) {
        const MeanCi& m = g.metrics.at(name + f);
        out << " | " << Fixed(m.mean) << " | " << Fixed(m.ci95);
      }
    out << " | " << Fixed(g.metrics.at("r2_100").mean) << " | "
        << Fixed(g.metrics.at(cumulative).mean) << " |\n";
  }
  return out.str();
}

std::string Signed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.5f", v);
  return buf;
}

// One row per (fleet, other planner): RMSE_100 and weighted peak RMSE_100 paired.
std::string PairedTable(const EvaluationResult& r) {
  const Result<std::vector<PairedDifference>> paired = FirstAgainstEachOther(r);
  if (!paired.ok()) return "No paired table: " + paired.message() + "\n";
  if (paired.value().empty()) return "";
  const std::string& first = r.planners[0];
  std::ostringstream out;
  out << "Paired on the same episodes: d = " << first << " - other at 100%, negative where "
      << first << "'s error is lower; verdict: the CI 95% of d below 0 (lower), above (higher), "
      << "or holding 0 (unresolved).\n\n";
  out << "| Agents | " << first << " against | d RMSE 100% | CI 95% | " << first
      << " lower in | verdict | d wRMSE peaks 100% | CI 95% | " << first
      << " lower in | verdict |\n|---|---|---:|---:|---:|---|---:|---:|---:|---|\n";
  const std::vector<PairedDifference>& rows = paired.value();
  for (size_t i = 0; i + 1 < rows.size(); i += 2) {  // rmse_100, then wrmse_peaks_100
    out << "| " << SdsText(rows[i].sds) << " | " << rows[i].other;
    for (const PairedDifference* p : {&rows[i], &rows[i + 1]})
      out << " | " << Signed(p->difference.mean) << " | " << Fixed(p->difference.ci95, 5) << " | "
          << p->lower << " of " << p->episodes << " | " << VerdictName(p->verdict);
    out << " |\n";
  }
  return out.str();
}

}  // namespace

std::string MarkdownTables(const EvaluationResult& r) {
  const std::string paired = PairedTable(r);
  return Table(r, "rmse", "wrmse_peaks", "RMSE", "wRMSE peaks", "crmse", "CRMSE") + "\n" +
         Table(r, "mse", "wmse_peaks", "MSE", "wMSE peaks", "cmse", "CMSE") +
         (paired.empty() ? "" : "\n" + paired);
}

std::string PerStepCsv(const EvaluationResult& r) {
  std::ostringstream out;
  out << "planner,sds,episode,step,active,rmse,wrmse_peaks,mse,wmse_peaks,r2,mean_reward\n";
  char buf[256];
  for (const EpisodeOutcome& e : r.episodes) {
    std::string sds;
    for (size_t i = 0; i < r.sd_sets[e.set].size(); ++i)
      sds += (i ? ";" : "") + Fixed(r.sd_sets[e.set][i], 3);
    for (size_t t = 0; t < e.metrics.size(); ++t) {
      const StepMetrics& m = e.metrics[t];
      std::snprintf(buf, sizeof buf, ",%llu,%zu,%d,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n",
                    static_cast<unsigned long long>(e.episode), t, e.active[t], m.rmse,
                    m.wrmse_peaks, m.mse, m.wmse_peaks, m.r2, e.mean_rewards[t]);
      out << r.planners[e.planner] << "," << sds << buf;
    }
  }
  return out.str();
}

}  // namespace lakewatch
