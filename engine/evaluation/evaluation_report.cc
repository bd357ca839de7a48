#include "evaluation/evaluation_report.h"

#include <cstdio>
#include <sstream>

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

}  // namespace

std::string MarkdownTables(const EvaluationResult& r) {
  return Table(r, "rmse", "wrmse_peaks", "RMSE", "wRMSE peaks", "crmse", "CRMSE") + "\n" +
         Table(r, "mse", "wmse_peaks", "MSE", "wMSE peaks", "cmse", "CMSE");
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
