#include "cli/train_command.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include "cli/flags.h"
#include "cli/progress_bar.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "rl/training_run.h"

namespace lakewatch {

namespace fs = std::filesystem;

int TrainCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("train",
                "Trains the shared Dueling Double DQN (paper Algorithm 1) and writes, in --out:\n"
                "config.json (resolved), log.csv (one line per episode: return, loss, epsilon,\n"
                "beta, length), eval.csv (greedy evaluations), checkpoint/ (network, optimizer,\n"
                "replay buffer, counters; written atomically), policy.pt (the latest network),\n"
                "snapshots/episode_N.pt (each evaluated network) and best.pt (the evaluated\n"
                "network with the lowest weighted peak RMSE).");
  flags.Add("config", "FILE", "training config JSON (configs/train/*.json)");
  flags.Add("out", "DIR", "output folder (refused if it holds a checkpoint, unless --resume)");
  flags.Add("episodes", "N", "total episodes (overrides the config)");
  flags.Add("map", "NAME", "built-in map; default: the config's environment.map");
  flags.Add("map-file", "PATH", "map file instead of a built-in map");
  flags.AddSwitch("resume", "continue from --out's last checkpoint");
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
  if (!flags.Has("out")) return fail("train: --out DIR is required");
  TrainingConfig config;
  config.environment.fleet.random_sds = true;  // training draws SDs per episode (spec §3)
  if (flags.Has("config")) {
    Result<nlohmann::json> read = ReadJsonFile(flags.Get("config"), "training config");
    if (!read.ok()) return fail(read.message());
    st = ApplyTrainingJson(read.value(), config);
    if (!st.ok()) return fail(flags.Get("config") + ": " + st.message());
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

  const std::string dir = flags.Get("out");
  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  ProgressBar bar(err, terminal, "train", "episodes", !flags.Switch("quiet"));
  TrainingRunHooks hooks;
  hooks.on_start = [&](DdqnTrainer& trainer) {
    out << "train: map " << trainer.config().environment.map << ", "
        << trainer.learner().parameter_count() << " parameters ("
        << config.learner.network.architecture << "), episodes " << trainer.episode() << ".."
        << config.episodes - 1 << ", out " << dir << "\n";
  };
  hooks.on_episode = [&](const EpisodeLog& e) { bar.Update(e.episode + 1, config.episodes); };
  Result<TrainingRunResult> run =
      RunTraining(config, map.take(), dir, flags.Switch("resume"), hooks);
  if (!run.ok()) return fail(run.message());
  bar.Finish();
  out << "train: done, " << run.value().episodes_done << " episodes; policy " << dir
      << "/policy.pt\n";
  return 0;
}

}  // namespace lakewatch
