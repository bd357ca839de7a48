#include "cli/evaluate_command.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "cli/environment_flags.h"
#include "cli/planner_flags.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "core/sweep_grid_json.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"
#include "evaluation/partial_result.h"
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

Result<std::pair<int, int>> ParseShard(const std::string& text) {
  auto number = [](const char* what, const std::string& v) -> Result<int> {
    if (v.empty() || v.size() > 7 || v.find_first_not_of("0123456789") != std::string::npos)
      return Status::InvalidArgument(std::string("--shard: ") + what + " \"" + v +
                                     "\" is not a count");
    return std::stoi(v);
  };
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? v : "";
  };
  std::string index, count;
  if (text == "slurm") {
    if (env("SLURM_ARRAY_TASK_ID").empty() || env("SLURM_ARRAY_TASK_COUNT").empty())
      return Status::InvalidArgument(
          "--shard slurm: SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are not set");
    Result<int> id = number("SLURM_ARRAY_TASK_ID", env("SLURM_ARRAY_TASK_ID"));
    Result<int> min =
        number("SLURM_ARRAY_TASK_MIN",
               env("SLURM_ARRAY_TASK_MIN").empty() ? "0" : env("SLURM_ARRAY_TASK_MIN"));
    if (!id.ok()) return id.status();
    if (!min.ok()) return min.status();
    index = std::to_string(id.value() - min.value());
    count = env("SLURM_ARRAY_TASK_COUNT");
  } else if (text.rfind("indexed/", 0) == 0) {
    if (env("JOB_COMPLETION_INDEX").empty())
      return Status::InvalidArgument("--shard indexed/N: JOB_COMPLETION_INDEX is not set");
    index = env("JOB_COMPLETION_INDEX");
    count = text.substr(8);
  } else {
    const size_t slash = text.find('/');
    if (slash == std::string::npos)
      return Status::InvalidArgument("--shard: expected I/N, slurm or indexed/N, got \"" + text +
                                     "\"");
    index = text.substr(0, slash);
    count = text.substr(slash + 1);
  }
  Result<int> i = number("index", index), n = number("count", count);
  if (!i.ok()) return i.status();
  if (!n.ok()) return n.status();
  if (n.value() < 1 || i.value() >= n.value())
    return Status::InvalidArgument("--shard: shard " + index + " of " + count +
                                   " does not exist (0 <= I < N)");
  return std::make_pair(i.value(), n.value());
}

namespace {

// `evaluate --sweep FILE`: every point of the grid, in order; with --shard, this shard's
// units over all points (numbered across the points), written as one sweep partial.
int RunSweep(const FlagSet& flags, std::ostream& out, std::ostream& err) {
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  for (const char* other :
       {"config", "sds", "planners", "episodes", "first-episode", "csv", "policies"})
    if (flags.Has(other))
      return fail(std::string("evaluate --sweep: --") + other + " goes in the sweep file");
  Result<nlohmann::json> file = ReadJsonFile(flags.Get("sweep"), "sweep");
  if (!file.ok()) return fail(file.message());
  Result<std::vector<SweepPoint>> points = ExpandSweep(file.value());
  if (!points.ok()) return fail(flags.Get("sweep") + ": " + points.message());
  int index = 0, count = 1;
  if (flags.Has("shard")) {
    Result<std::pair<int, int>> shard = ParseShard(flags.Get("shard"));
    if (!shard.ok()) return fail(shard.message());
    index = shard.value().first;
    count = shard.value().second;
    if (!flags.Has("partial")) return fail("evaluate: --shard needs --partial PATH");
  }
  Result<int64_t> threads = flags.GetInt("threads", 0, 1024);
  if (!threads.ok()) return fail(threads.message());
  nlohmann::json parts = nlohmann::json::array(), results = nlohmann::json::array();
  int64_t offset = 0;
  for (const SweepPoint& point : points.value()) {
    EvaluationSpec spec = point.spec;
    Result<GridMap> map = flags.Has("map-file") ? LoadMapFile(flags.Get("map-file"))
                                                : LoadBuiltinMap(spec.config.map);
    if (!map.ok()) return fail(map.message());
    spec.map = map.take();
    if (spec.sd_sets.empty()) spec.sd_sets.push_back(spec.config.fleet.sensor_sds);
    if (spec.planners.empty()) spec.planners = SplitCommas(flags.Get("planners"));
    spec.threads = static_cast<int>(threads.value());
    const bool ddqn =
        std::find(spec.planners.begin(), spec.planners.end(), "ddqn") != spec.planners.end();
    Result<PlannerMaker> maker = PlannerMakerFromFlags(flags, spec.map, ddqn);
    if (!maker.ok()) return fail(maker.message());
    spec.make_planner = maker.take();
    Result<int64_t> units = WorkUnits(spec);
    if (!units.ok()) return fail(units.message());
    spec.shard_index = index;
    spec.shard_count = count;
    spec.shard_offset = offset;
    offset += units.value();
    Result<EvaluationResult> r = RunEvaluation(spec);
    if (!r.ok()) return fail("sweep point " + SettingsText(point.settings) + ": " + r.message());
    if (flags.Has("shard")) {
      parts.push_back(
          {{"values", SettingsToJson(point.settings)}, {"partial", PartialToJson(r.value())}});
    } else {
      out << "## sweep point " << SettingsText(point.settings) << "\n\n"
          << MarkdownTables(r.value()) << "\n";
      results.push_back(
          {{"values", SettingsToJson(point.settings)}, {"result", ToJson(r.value())}});
    }
  }
  if (flags.Has("shard")) {
    const nlohmann::json j = {{"lakewatch_partial_sweep", 1},
                              {"shard", {{"index", index}, {"count", count}}},
                              {"points", parts}};
    Status st = WriteFileAtomically(flags.Get("partial"), j.dump() + "\n");
    if (!st.ok()) return fail(st.message());
    out << "evaluate: sweep shard " << index << " of " << count << ", " << parts.size()
        << " points; wrote " << flags.Get("partial") << "\n";
    return 0;
  }
  if (flags.Has("json")) {
    Status st =
        WriteFileAtomically(flags.Get("json"), nlohmann::json{{"sweep", results}}.dump(1) + "\n");
    if (!st.ok()) return fail(st.message());
    out << "wrote " << flags.Get("json") << "\n";
  }
  return 0;
}

}  // namespace

int EvaluateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("evaluate",
                "Runs every planner on every fleet for the same episodes (same ground truths\n"
                "and deployments) and prints the paper's Table 4: RMSE and weighted peak RMSE\n"
                "at 33/66/100% of the episode with 95% intervals, R2 and cumulative RMSE;\n"
                "then the first planner against each other, paired on the same episodes: the\n"
                "mean difference at 100% with its 95% interval and whether it settles which\n"
                "is lower.\n"
                "A config file may carry an \"evaluation\" section with sds_sets, planners and\n"
                "episodes (configs/eval/paper-table4.json); flags override it.");
  AddEnvironmentFlags(flags, /*repeated_sds=*/true);
  flags.Add("planners", "a,b,...", "planners to compare (random, lawnmower, pso, ddqn)",
            "random,lawnmower,pso");
  AddPolicyFlags(flags);
  AddPoliciesFlag(flags);
  flags.Add("episodes", "N", "episodes per planner and fleet", "100");
  flags.Add("first-episode", "K", "index of the first episode", "0");
  flags.Add("threads", "T", "worker threads; 0 = every core (results do not depend on it)", "0");
  flags.Add("shard", "I/N|slurm|indexed/N",
            "run shard I of N only (0-based); slurm: I, N from the job array; indexed/N: I "
            "from JOB_COMPLETION_INDEX");
  flags.Add("partial", "PATH", "with --shard: write this shard's partial result (for merge)");
  flags.Add("sweep", "FILE",
            "a sweep: {\"base\": SUITE, \"grid\": {\"dotted.key\": [values]}}, every point run "
            "(or sharded: one shard list over all points)");
  flags.Add("json", "PATH", "write the results as JSON (atomically)");
  flags.Add("csv", "PATH", "write per-step metrics of every episode as CSV (atomically)");
  flags.AddSwitch("quiet", "no progress bar");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  Status st = Status::Ok();
  if (flags.Has("sweep")) return RunSweep(flags, out, err);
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

  if (flags.Has("shard")) {
    Result<std::pair<int, int>> shard = ParseShard(flags.Get("shard"));
    if (!shard.ok()) return fail(shard.message());
    spec.shard_index = shard.value().first;
    spec.shard_count = shard.value().second;
    if (!flags.Has("partial")) return fail("evaluate: --shard needs --partial PATH");
    if (flags.Has("json") || flags.Has("csv"))
      return fail("evaluate: a shard writes --partial; lakewatch merge writes --json and --csv");
  } else if (flags.Has("partial")) {
    return fail("evaluate: --partial is for a shard (give --shard)");
  }

  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  Result<PlannerMaker> maker = Status::Internal("no planners");
  if (flags.Has("policies")) {
    // Each network is a planner of its own; "ddqn" alone would be ambiguous.
    if (flags.Has("policy")) return fail("evaluate: give --policy or --policies, not both");
    Result<std::vector<NamedPolicy>> named = PoliciesFromFlags(flags);
    if (!named.ok()) return fail(named.message());
    spec.planners.erase(std::remove(spec.planners.begin(), spec.planners.end(), "ddqn"),
                        spec.planners.end());
    for (const NamedPolicy& n : named.value()) spec.planners.push_back(n.planner);
    Result<double> epsilon = flags.GetDouble("epsilon", 0.0, 1.0);
    if (!epsilon.ok()) return fail(epsilon.message());
    Result<std::optional<int>> symmetries = SymmetriesFromFlags(flags);
    if (!symmetries.ok()) return fail(symmetries.message());
    maker = PlannersWithPolicies(named.value(), spec.map, epsilon.value(), symmetries.value());
  } else {
    const bool needs_ddqn =
        std::find(spec.planners.begin(), spec.planners.end(), "ddqn") != spec.planners.end();
    maker = PlannerMakerFromFlags(flags, spec.map, needs_ddqn);
  }
  if (!maker.ok()) return fail(maker.message());
  spec.make_planner = maker.take();
  ProgressBar bar(err, terminal, "evaluate", "episodes", !flags.Switch("quiet"));
  Result<EvaluationResult> result =
      RunEvaluation(spec, [&](int done, int total) { bar.Update(done, total); });
  bar.Finish();
  if (!result.ok()) return fail(result.message());
  const EvaluationResult& r = result.value();
  if (spec.shard_count > 1 || flags.Has("shard")) {
    st = WriteFileAtomically(flags.Get("partial"), PartialToJson(r).dump() + "\n");
    if (!st.ok()) return fail(st.message());
    out << "evaluate: shard " << spec.shard_index << " of " << spec.shard_count << ", "
        << r.episodes.size() << " episodes, " << r.wall_seconds << " s; wrote "
        << flags.Get("partial") << "\n";
    return 0;
  }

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
