#include "cli/train_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include "cli/flags.h"
#include "cli/progress_bar.h"
#include "common/stop_signals.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "rl/ddqn_learner.h"
#include "rl/distributed_training.h"
#include "rl/policy_header.h"
#include "rl/training_json.h"
#include "rl/training_run.h"
#include "rl/training_sweep.h"

namespace lakewatch {

namespace fs = std::filesystem;

namespace {

int Distributed(const FlagSet& flags, const TrainingConfig& config, GridMap map, std::ostream& out,
                std::ostream& err, const char* self) {
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  DistributedOptions o;
  std::vector<pid_t> children;
  if (flags.Has("actors")) {
    if (flags.Has("role") || flags.Has("rank") || flags.Has("world-size"))
      return fail("train: --actors K starts the learner and its actors itself; no --role/--rank");
    Result<int64_t> k = flags.GetInt("actors", 1, 256);
    if (!k.ok()) return fail(k.message());
    o.world_size = static_cast<int>(k.value()) + 1;
    const Result<int> port = FreeLoopbackPort();
    if (!port.ok()) return fail(port.message());
    o.port = port.value();
    const std::string rendezvous = "127.0.0.1:" + std::to_string(o.port);
    const std::string world = std::to_string(o.world_size);
    for (int r = 1; r < o.world_size; ++r) {
      std::vector<std::string> args = {self,           "train",          "--role",       "actor",
                                       "--rendezvous", rendezvous,       "--world-size", world,
                                       "--rank",       std::to_string(r)};
      for (const std::string& file : flags.GetAll("config"))
        args.insert(args.end(), {"--config", file});
      for (const char* name : {"map", "map-file", "episodes"})
        if (flags.Has(name)) args.insert(args.end(), {std::string("--") + name, flags.Get(name)});
      const pid_t pid = ::fork();
      if (pid == 0) {
        std::vector<char*> argv;
        for (std::string& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv("/proc/self/exe", argv.data());
        ::_exit(127);
      }
      children.push_back(pid);
    }
    out << "train: learner on " << rendezvous << ", " << k.value() << " local actor process(es)\n";
  } else {
    if (!flags.Has("rendezvous") || !flags.Has("world-size") || !flags.Has("rank"))
      return fail("train: --role needs --rendezvous HOST:PORT, --world-size W and --rank R");
    Status st = ParseRendezvous(flags.Get("rendezvous"), o);
    if (!st.ok()) return fail(st.message());
    Result<int64_t> w = flags.GetInt("world-size", 2, 1024);
    if (!w.ok()) return fail(w.message());
    Result<int64_t> r = flags.GetInt("rank", 0, w.value() - 1);
    if (!r.ok()) return fail(r.message());
    o.world_size = static_cast<int>(w.value());
    o.rank = static_cast<int>(r.value());
    const std::string role = flags.Get("role");
    if (role != "learner" && role != "actor") return fail("train: --role: learner or actor");
    if ((role == "learner") != (o.rank == 0))
      return fail("train: the learner is rank 0 and every actor has a rank from 1");
    if (role == "actor") {
      // An actor plays until the learner stops it: its own budget is unbounded.
      TrainingConfig actor = config;
      actor.episodes = 1 << 30;
      Result<ActorReport> a = RunActor(actor, std::move(map), o);
      if (!a.ok()) return fail(a.message());
      out << "train: actor " << o.rank << ": " << a.value().episodes << " episodes, "
          << a.value().weights_received << " weight updates received\n";
      return 0;
    }
  }
  // A learner resumes from --out's checkpoint (network, optimizer, replay, counters); its
  // actors count on from where it had them.
  o.resume = flags.Switch("resume");
  LearnerHooks hooks;
  hooks.on_actor_lost = [&](int rank, const std::string& why) {
    err << "lakewatch: train: actor " << rank << " lost (" << why << "); going on with the rest\n";
  };
  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  ProgressBar bar(err, terminal, "train", "episodes", !flags.Switch("quiet"));
  int received = 0;
  hooks.on_episode = [&](const ActorEpisode&) { bar.Update(++received, config.episodes); };
  Result<LearnerReport> report = RunLearner(config, std::move(map), flags.Get("out"), o, hooks);
  bar.Finish();
  for (pid_t pid : children) ::waitpid(pid, nullptr, 0);
  if (!report.ok()) return fail(report.message());
  const LearnerReport& r = report.value();
  out << "train: learner: " << r.episodes << " episodes (";
  for (const auto& [rank, n] : r.episodes_by_actor) out << "actor " << rank << ": " << n << " ";
  out << "), " << r.transitions << " transitions, " << r.updates << " updates, " << r.weights_sent
      << " weight broadcasts, " << r.fleet_steps << " environment steps in " << r.wall_seconds
      << " s (" << r.fleet_steps / std::max(1e-9, r.wall_seconds) << " steps/s)";
  if (!r.lost_actors.empty()) {
    out << ", lost actors:";
    for (int a : r.lost_actors) out << " " << a;
  }
  out << "; policy " << flags.Get("out") << "/policy.pt\n";
  return 0;
}

// train --sweep FILE --out DIR [--point K]: every point in turn, or one.
int Sweep(const FlagSet& flags, std::ostream& out, std::ostream& err) {
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  for (const char* other : {"config", "map", "map-file", "init-policy", "role", "actors",
                            "rendezvous", "world-size", "rank"})
    if (flags.Has(other))
      return fail(std::string("train: --sweep runs each point from its own config; no --") + other);
  if (flags.Switch("resume"))
    return fail("train: --sweep needs no --resume: an interrupted point resumes by itself");
  if (!flags.Has("out")) return fail("train: --out DIR is required");
  Result<nlohmann::json> file = ReadJsonFile(flags.Get("sweep"), "sweep");
  if (!file.ok()) return fail(file.message());
  TrainingConfig defaults;
  defaults.environment.fleet.random_sds =
      true;  // training draws SDs per episode (docs/implementation-notes.md §3)
  Result<std::vector<TrainingSweepPoint>> points = ReadTrainingSweep(file.value(), defaults);
  if (!points.ok()) return fail(flags.Get("sweep") + ": " + points.message());
  if (flags.Has("episodes")) {
    const Result<int64_t> n = flags.GetInt("episodes", 1, 100000000);
    if (!n.ok()) return fail(n.message());
    for (TrainingSweepPoint& p : points.value()) p.config.episodes = static_cast<int>(n.value());
  }
  const std::string dir = flags.Get("out");
  Status st = PrepareSweepDir(points.value(), dir);
  if (!st.ok()) return fail(st.message());
  const int count = static_cast<int>(points.value().size());
  int first = 0, last = count - 1;
  if (flags.Has("point")) {
    const Result<int64_t> k = flags.GetInt("point", 0, count - 1);
    if (!k.ok()) return fail(k.message());
    first = last = static_cast<int>(k.value());
  }
  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  for (int k = first; k <= last; ++k) {
    const TrainingSweepPoint& p = points.value()[k];
    out << "sweep: point " << k << " of " << count << " " << SettingsText(p.settings) << ", "
        << SweepPointDir(dir, k) << "\n";
    ProgressBar bar(err, terminal, "point " + std::to_string(k), "episodes",
                    !flags.Switch("quiet"));
    TrainingRunHooks hooks;
    hooks.on_episode = [&](const EpisodeLog& e) { bar.Update(e.episode + 1, p.config.episodes); };
    Result<TrainingRunResult> run = RunSweepPoint(points.value(), k, dir, hooks);
    if (!run.ok()) return fail("sweep point " + std::to_string(k) + ": " + run.message());
    bar.Finish();
    out << "sweep: point " << k << " done, " << run.value().episodes_done << " episodes\n";
  }
  return 0;
}

}  // namespace

int TrainCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("train",
                "Trains the shared Dueling Double DQN (paper Algorithm 1) and writes, in --out:\n"
                "config.json (resolved), log.csv (one line per episode: return, loss, epsilon,\n"
                "beta, length), eval.csv (greedy evaluations), checkpoint/ (network, optimizer,\n"
                "replay buffer, counters; written atomically), policy.pt (the latest network),\n"
                "snapshots/episode_N.pt (each evaluated network) and best.pt (the evaluated\n"
                "network with the lowest weighted peak RMSE). Ctrl-C (SIGINT) or SIGTERM stops\n"
                "after the episode under way with a checkpoint (go on with --resume); a second\n"
                "one ends at once.");
  flags.AddRepeated("config", "FILE",
                    "training config JSON (configs/train/*.json) over the built-in defaults; "
                    "several are applied in order, each over the last");
  flags.Add("out", "DIR", "output folder (refused if it holds a checkpoint, unless --resume)");
  flags.Add("episodes", "N", "total episodes (overrides the config)");
  flags.Add("map", "NAME", "built-in map; default: the config's environment.map");
  flags.Add("map-file", "PATH", "map file instead of a built-in map");
  flags.AddSwitch("resume",
                  "continue from --out's last checkpoint (a distributed learner too: its "
                  "replay, network, optimizer and counters)");
  flags.Add("max-seconds", "S",
            "stop after the episode under way once this process has trained S seconds of wall "
            "time, with a checkpoint (a time budget; go on with --resume)");
  flags.Add("init-policy", "FILE",
            "start a new run from this policy's network (a committed snapshot, when the "
            "checkpoint is gone); optimizer, replay and schedules start afresh; a foveated "
            "policy may start a foveated-sigma run, its weights on the uncertainty at zero");
  flags.Add("role", "learner|actor", "distributed (Ape-X) training: this process's role");
  flags.Add("rendezvous", "HOST:PORT", "distributed: the learner's address (its TCPStore)");
  flags.Add("world-size", "W", "distributed: the learner and its actors");
  flags.Add("rank", "R", "distributed: 0 for the learner, 1..W-1 for actors");
  flags.Add("actors", "K", "distributed on this machine: a learner here and K actor processes");
  flags.Add("sweep", "FILE",
            "a training sweep {\"base\": CONFIG, \"grid\": {\"dotted.key\": [values]}}: each "
            "point into --out/point-K (resumed if interrupted, skipped if finished)");
  flags.Add("point", "K", "with --sweep: run point K only (0-based), e.g. one task of an array");
  flags.Add("threads", "N",
            "the learner's torch threads, single-process runs (default: 1; 2 trains about "
            "30% more episodes per hour on an otherwise idle 2-core machine, and can be slower "
            "when the other core is busy; results may differ in the last bits from one thread's)");
  flags.AddSwitch("quiet", "no progress bar");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  if ((flags.Has("sweep") || flags.Has("role") || flags.Has("actors")) && flags.Has("threads")) {
    err << "lakewatch: train: --threads is for a single-process run (not --sweep, --role or "
           "--actors)\n";
    return 2;
  }
  if (flags.Has("sweep") && flags.Has("max-seconds")) {
    err << "lakewatch: train: --max-seconds is for a single run (not --sweep)\n";
    return 2;
  }
  if (flags.Has("sweep")) return Sweep(flags, out, err);
  if (flags.Has("point")) {
    err << "lakewatch: train: --point K needs --sweep FILE\n";
    return 2;
  }
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  Status st = Status::Ok();
  if (!flags.Has("out") && flags.Get("role") != "actor")
    return fail("train: --out DIR is required");
  TrainingConfig config;
  config.environment.fleet.random_sds =
      true;  // training draws SDs per episode (docs/implementation-notes.md §3)
  for (const std::string& file : flags.GetAll("config")) {
    Result<nlohmann::json> read = ReadJsonFile(file, "training config");
    if (!read.ok()) return fail(read.message());
    st = ApplyTrainingJson(read.value(), config);
    if (!st.ok()) return fail(file + ": " + st.message());
  }
  if (flags.Has("episodes")) {
    const Result<int64_t> n = flags.GetInt("episodes", 1, 100000000);
    if (!n.ok()) return fail(n.message());
    config.episodes = static_cast<int>(n.value());
  }
  if (flags.Has("map") && flags.Has("map-file")) return fail("give either --map or --map-file");
  if (flags.Has("map")) config.environment.map = flags.Get("map");
  Result<GridMap> map = flags.Has("map-file") ? LoadMapFile(flags.Get("map-file"))
                                              : LoadBuiltinMap(config.environment.map);
  if (!map.ok()) return fail(map.message());
  config.environment.map = map.value().name();

  if (flags.Has("max-seconds") && (flags.Has("role") || flags.Has("actors")))
    return fail("train: --max-seconds is for a single-process run (not --role or --actors)");
  if (flags.Has("role") || flags.Has("actors"))
    return Distributed(flags, config, map.take(), out, err, argv[0]);

  int threads = 1;
  if (flags.Has("threads")) {
    const Result<int64_t> n = flags.GetInt("threads", 1, 64);
    if (!n.ok()) return fail(n.message());
    threads = static_cast<int>(n.value());
  }
  const std::string dir = flags.Get("out");
  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  ProgressBar bar(err, terminal, "train", "episodes", !flags.Switch("quiet"));
  TrainingRunHooks hooks;
  hooks.on_start = [&](DdqnTrainer& trainer) {
    out << "train: map " << trainer.config().environment.map << ", "
        << trainer.learner().parameter_count() << " parameters ("
        << config.learner.network.architecture << "), " << threads << " torch thread"
        << (threads == 1 ? "" : "s") << ", episodes " << trainer.episode() << ".."
        << config.episodes - 1 << ", out " << dir << "\n";
    if (!flags.Get("init-policy").empty()) {
      const Result<PolicyHeader> from = ReadPolicyHeader(flags.Get("init-policy"));
      if (from.ok() && DdqnLearner::Widens(from.value(), config.learner.network))
        out << "train: --init-policy is a foveated network: its weights start this "
            << config.learner.network.architecture
            << " one, whose weights on the uncertainty planes start at zero\n";
    }
  };
  hooks.on_episode = [&](const EpisodeLog& e) { bar.Update(e.episode + 1, config.episodes); };
  double max_seconds = std::numeric_limits<double>::infinity();
  if (flags.Has("max-seconds")) {
    const Result<double> s = flags.GetDouble("max-seconds", 1e-3, 1e9);
    if (!s.ok()) return fail(s.message());
    max_seconds = s.value();
  }
  // Ctrl-C or SIGTERM: a checkpoint and the end; a second one ends at once.
  const StopSignals stop({SIGINT, SIGTERM}, /*second_ends_at_once=*/true);
  const auto started = std::chrono::steady_clock::now();
  bool out_of_time = false;
  hooks.should_stop = [&] {
    out_of_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >=
        max_seconds;
    return stop.requested() || out_of_time;
  };
  Result<TrainingRunResult> run =
      RunTraining(config, map.take(), dir,
                  TrainingStart{flags.Switch("resume"), flags.Get("init-policy"), threads}, hooks);
  if (!run.ok()) return fail(run.message());
  bar.Finish();
  if (run.value().stopped) {
    out << "train: stopped " << (out_of_time ? "at --max-seconds" : "by a signal") << " after "
        << run.value().episodes_done << " episodes, checkpoint in " << dir
        << "/checkpoint; go on with --resume\n";
    return 0;
  }
  out << "train: done, " << run.value().episodes_done << " episodes; policy " << dir
      << "/policy.pt\n";
  return 0;
}

}  // namespace lakewatch
