#include "cli/mission_command.h"

#include <cstdio>
#include <numeric>

#include "cli/environment_flags.h"
#include "cli/planner_flags.h"
#include "core/atomic_file.h"
#include "core/episode_record_json.h"
#include "core/metrics.h"
#include "planners/planner_factory.h"
#include "planners/run_episode.h"

namespace lakewatch {

namespace {
std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
}  // namespace

int MissionCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("mission",
                "Runs one episode (a mission of the whole fleet until every agent's budget is\n"
                "spent) and prints its metrics at every step from step 0.");
  AddEnvironmentFlags(flags);
  flags.Add("planner", "NAME", "planner: random, lawnmower, pso or ddqn", "random");
  AddPolicyFlags(flags);
  flags.Add("episode", "K", "episode index: which ground truth and deployment of the seed", "0");
  flags.Add("json", "PATH", "write the whole episode as JSON (written atomically)");
  flags.AddSwitch("step-maps", "--json: keep every step's GP mean, std and knowledge maps");
  flags.AddSwitch("quiet", "print only the summary, not every step");
  Status st = flags.Parse(argc, argv, 2);
  if (!st.ok()) {
    err << "lakewatch: " << st.message() << "\n";
    return 2;
  }
  if (flags.help_requested()) {
    out << flags.Usage();
    return 0;
  }
  Result<Scenario> scenario = ScenarioFromFlags(flags);
  if (!scenario.ok()) {
    err << "lakewatch: " << scenario.message() << "\n";
    return 2;
  }
  Result<int64_t> episode_index = flags.GetInt("episode", 0, INT64_MAX);
  if (!episode_index.ok()) {
    err << "lakewatch: " << episode_index.message() << "\n";
    return 2;
  }
  Result<PlannerMaker> maker =
      PlannerMakerFromFlags(flags, scenario.value().map(), flags.Get("planner") == "ddqn");
  if (!maker.ok()) {
    err << "lakewatch: " << maker.message() << "\n";
    return 2;
  }
  Result<std::unique_ptr<Planner>> planner =
      maker.value()(flags.Get("planner"), scenario.value().config());
  if (!planner.ok()) {
    err << "lakewatch: " << planner.message() << "\n";
    return 2;
  }

  const Scenario& s = scenario.value();
  const GridMap& map = s.map();
  Episode episode(s, static_cast<uint64_t>(episode_index.value()));
  out << "mission: map " << map.name() << " (" << map.rows() << "x" << map.cols() << ", "
      << map.water_cells().size() << " water cells), planner " << planner.value()->name()
      << ", seed " << s.config().seed << ", episode " << episode_index.value() << "\n";
  out << "agents:";
  for (const AgentState& a : episode.agents())
    out << " SD " << Fmt("%.3f", a.sd) << " at (" << a.position.row << "," << a.position.col << ")";
  out << "\n";
  const bool quiet = flags.Switch("quiet");
  if (!quiet) out << "   t  active      RMSE  wRMSE_peaks        R2  mean_reward\n";
  auto print_step = [&](const Episode& e) {
    if (quiet) return;
    double reward = 0.0;
    for (const AgentState& a : e.agents()) reward += e.t() > 0 && a.acted_last ? a.last_reward : 0;
    reward /= static_cast<double>(e.agents().size());
    const StepMetrics& m = e.metrics();
    char line[128];
    std::snprintf(line, sizeof line, "%4d  %6d  %8.4f  %11.4f  %8.4f  %11.4f\n", e.t(),
                  e.num_active(), m.rmse, m.wrmse_peaks, m.r2, reward);
    out << line;
  };
  EpisodeRecord record =
      RunEpisodeToEnd(episode, *planner.value(), print_step, flags.Switch("step-maps"));

  std::vector<double> rmse, wrmse;
  for (const StepRecord& r : record.steps) {
    rmse.push_back(r.metrics.rmse);
    wrmse.push_back(r.metrics.wrmse_peaks);
  }
  const int horizon = s.config().max_steps();
  out << "summary: " << record.steps.size() - 1 << " steps, RMSE 33/66/100% "
      << Fmt("%.4f", ValueAtFraction(rmse, 0.33)) << " / "
      << Fmt("%.4f", ValueAtFraction(rmse, 0.66)) << " / "
      << Fmt("%.4f", ValueAtFraction(rmse, 1.0)) << ", weighted peak RMSE 100% "
      << Fmt("%.4f", wrmse.back()) << ", R2 100% " << Fmt("%.4f", record.steps.back().metrics.r2)
      << ", cumulative RMSE " << Fmt("%.3f", CumulativeOver(rmse, horizon)) << ", collisions "
      << episode.total_collisions() << "\n";

  if (flags.Has("json")) {
    st = WriteFileAtomically(flags.Get("json"), ToJson(record, map).dump() + "\n");
    if (!st.ok()) {
      err << "lakewatch: " << st.message() << "\n";
      return 2;
    }
    out << "wrote " << flags.Get("json") << "\n";
  }
  return 0;
}

}  // namespace lakewatch
