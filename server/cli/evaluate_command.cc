#include "cli/evaluate_command.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <sstream>

#include "cli/environment_flags.h"
#include "cli/planner_flags.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "evaluation/evaluation_report.h"
#include "planners/planner_factory.h"

namespace lakewatch {

namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

}  // namespace

int EvaluateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("evaluate",
                "Runs every planner on every fleet for the same episodes (same ground truths\n"
                "and deployments) and prints the paper's Table 4: RMSE and weighted peak RMSE\n"
                "at 33/66/100% of the episode with 95% intervals, R2 and cumulative RMSE.\n"
                "A config file may carry an \"evaluation\" section with sds_sets, planners and\n"
                "episodes (configs/eval/paper-table4.json); flags override it.");
  AddEnvironmentFlags(flags, /*repeated_sds=*/true);
  flags.Add("planners", "a,b,...", "planners to compare (random, lawnmower, pso, ddqn)",
            "random,lawnmower,pso");
  AddPolicyFlags(flags);
  flags.Add("episodes", "N", "episodes per planner and fleet", "100");
  flags.Add("first-episode", "K", "index of the first episode", "0");
  flags.Add("threads", "T", "worker threads; 0 = every core (results do not depend on it)", "0");
  flags.Add("json", "PATH", "write the results as JSON (atomically)");
  flags.Add("csv", "PATH", "write per-step metrics of every episode as CSV (atomically)");
  flags.AddSwitch("quiet", "no progress bar");
  Status st = flags.Parse(argc, argv, 2);
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  if (!st.ok()) return fail(st.message());
  if (flags.help_requested()) {
    out << flags.Usage();
    return 0;
  }
  Result<ResolvedEnvironment> env = EnvironmentFromFlags(flags, /*allow_evaluation=*/true);
  if (!env.ok()) return fail(env.message());

  EvaluationSpec spec;
  spec.config = env.value().config;
  spec.map = env.value().map;
  spec.planners = SplitCommas(flags.Get("planners"));
  if (const Result<int64_t> e = flags.GetInt("episodes", 1, 1000000); e.ok()) {
    spec.episodes = static_cast<int>(e.value());
  } else {
    return fail(e.message());
  }
  if (!env.value().evaluation.is_null()) {
    st = ApplyEvaluationSection(env.value().evaluation, spec);
    if (!st.ok()) return fail(st.message());
    // Flags given explicitly win over the suite file.
    if (flags.Has("planners")) spec.planners = SplitCommas(flags.Get("planners"));
    if (flags.Has("episodes"))
      spec.episodes = static_cast<int>(flags.GetInt("episodes", 1, 1000000).value());
  }
  if (flags.Has("sds")) {
    spec.sd_sets.clear();
    for (const std::string& v : flags.GetAll("sds")) {
      Result<std::vector<double>> sds = flags.ParseDoubleList("sds", v, 0.0, 10.0);
      if (!sds.ok()) return fail(sds.message());
      spec.sd_sets.push_back(sds.value());
    }
  }
  if (spec.sd_sets.empty()) spec.sd_sets.push_back(spec.config.fleet.sensor_sds);
  const Result<int64_t> first = flags.GetInt("first-episode", 0, INT64_MAX);
  if (!first.ok()) return fail(first.message());
  spec.first_episode = static_cast<uint64_t>(first.value());
  const Result<int64_t> threads = flags.GetInt("threads", 0, 1024);
  if (!threads.ok()) return fail(threads.message());
  spec.threads = static_cast<int>(threads.value());

  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  const bool needs_ddqn =
      std::find(spec.planners.begin(), spec.planners.end(), "ddqn") != spec.planners.end();
  Result<PlannerMaker> maker = PlannerMakerFromFlags(flags, spec.map, needs_ddqn);
  if (!maker.ok()) return fail(maker.message());
  spec.make_planner = maker.take();
  ProgressBar bar(err, terminal, "evaluate", "episodes", !flags.Switch("quiet"));
  Result<EvaluationResult> result =
      RunEvaluation(spec, [&](int done, int total) { bar.Update(done, total); });
  bar.Finish();
  if (!result.ok()) return fail(result.message());
  const EvaluationResult& r = result.value();

  out << "evaluate: map " << spec.map.name() << " (" << spec.map.rows() << "x" << spec.map.cols()
      << ", " << spec.map.water_cells().size() << " water cells), seed " << spec.config.seed
      << ", episodes " << spec.first_episode << ".." << spec.first_episode + spec.episodes - 1
      << ", " << r.sd_sets.size() << " fleet(s) x " << r.planners.size() << " planner(s), "
      << r.threads << " thread(s), " << r.wall_seconds << " s\n\n";
  out << MarkdownTables(r);
  if (flags.Has("json")) {
    st = WriteFileAtomically(flags.Get("json"), ToJson(r).dump(1) + "\n");
    if (!st.ok()) return fail(st.message());
    out << "\nwrote " << flags.Get("json") << "\n";
  }
  if (flags.Has("csv")) {
    st = WriteFileAtomically(flags.Get("csv"), PerStepCsv(r));
    if (!st.ok()) return fail(st.message());
    out << "wrote " << flags.Get("csv") << "\n";
  }
  return 0;
}

}  // namespace lakewatch
