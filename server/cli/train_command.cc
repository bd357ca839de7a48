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
#include "rl/ddqn_trainer.h"

namespace lakewatch {

namespace fs = std::filesystem;

namespace {
// The lowest weighted peak RMSE in an eval.csv so far (infinity if none), so that a
// resumed run keeps best.pt's meaning.
double BestEvaluatedWrmse(const std::string& path) {
  double best = std::numeric_limits<double>::infinity();
  std::ifstream in(path);
  std::string row;
  std::getline(in, row);  // header
  while (std::getline(in, row)) {
    double episode = 0, rmse = 0, wrmse = 0;
    if (std::sscanf(row.c_str(), "%lf,%lf,%lf", &episode, &rmse, &wrmse) == 3)
      best = std::min(best, wrmse);
  }
  return best;
}
}  // namespace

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
  const std::string checkpoint = dir + "/checkpoint";
  const bool resume = flags.Switch("resume");
  if (!resume && fs::exists(checkpoint + "/trainer.json"))
    return fail(dir + ": holds a checkpoint; use --resume to continue it or another --out");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(dir + ": cannot create: " + ec.message());

  ConfigureTorchForCpu();
  Result<std::unique_ptr<DdqnTrainer>> made = DdqnTrainer::Create(config, map.take());
  if (!made.ok()) return fail(made.message());
  DdqnTrainer& trainer = *made.value();
  if (resume) {
    st = trainer.LoadCheckpoint(checkpoint);
    if (!st.ok()) return fail(st.message());
  }
  st = WriteFileAtomically(dir + "/config.json", ToJson(config).dump(1) + "\n");
  if (!st.ok()) return fail(st.message());

  const bool fresh_log = !resume || !fs::exists(dir + "/log.csv");
  std::ofstream log(dir + "/log.csv", fresh_log ? std::ios::trunc : std::ios::app);
  std::ofstream eval(dir + "/eval.csv", fresh_log ? std::ios::trunc : std::ios::app);
  if (!log || !eval) return fail(dir + ": cannot write the logs");
  if (fresh_log) {
    log << "episode,return,loss,updates,epsilon,beta,length,fleet_steps,buffer,seconds\n";
    eval << "episode,rmse_100,wrmse_peaks_100,return\n";
  }
  out << "train: map " << trainer.config().environment.map << ", "
      << trainer.learner().parameter_count() << " parameters ("
      << config.learner.network.architecture << "), episodes " << trainer.episode() << ".."
      << config.episodes - 1 << ", out " << dir << "\n";
  const bool terminal = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
  ProgressBar bar(err, terminal, "train", "episodes", !flags.Switch("quiet"));
  char line[256];
  fs::create_directories(dir + "/snapshots", ec);
  if (ec) return fail(dir + "/snapshots: cannot create: " + ec.message());
  double best_wrmse = BestEvaluatedWrmse(dir + "/eval.csv");
  while (!trainer.done()) {
    const EpisodeLog e = trainer.RunEpisode();
    std::snprintf(line, sizeof line, "%d,%.6g,%.6g,%d,%.4f,%.4f,%d,%lld,%d,%.1f\n", e.episode,
                  e.episode_return, e.loss, e.updates, e.epsilon, e.beta, e.length,
                  static_cast<long long>(e.fleet_steps), e.buffer_size, e.seconds);
    log << line << std::flush;
    const int done = trainer.episode();
    if (config.eval_every > 0 && done % config.eval_every == 0) {
      const EvaluationLog v = trainer.Evaluate();
      std::snprintf(line, sizeof line, "%d,%.6g,%.6g,%.6g\n", done, v.rmse_100, v.wrmse_peaks_100,
                    v.episode_return);
      eval << line << std::flush;
      // Every evaluated network is kept (network only, ~3 MB), and the one with the
      // lowest weighted peak error so far as best.pt (the paper favours peaks, §V-C).
      st = trainer.learner().Save(dir + "/snapshots/episode_" + std::to_string(done) + ".pt",
                                  /*training_state=*/false);
      if (st.ok() && v.wrmse_peaks_100 < best_wrmse) {
        best_wrmse = v.wrmse_peaks_100;
        st = trainer.learner().Save(dir + "/best.pt", /*training_state=*/false);
      }
      if (!st.ok()) return fail(st.message());
    }
    if ((config.checkpoint_every > 0 && done % config.checkpoint_every == 0) || trainer.done()) {
      st = trainer.SaveCheckpoint(checkpoint);
      if (st.ok()) st = trainer.learner().Save(dir + "/policy.pt", /*training_state=*/false);
      if (!st.ok()) return fail(st.message());
    }
    bar.Update(done, config.episodes);
  }
  bar.Finish();
  out << "train: done, " << trainer.episode() << " episodes; policy " << dir << "/policy.pt\n";
  return 0;
}

}  // namespace lakewatch
