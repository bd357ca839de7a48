#include "rl/training_run.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/atomic_file.h"
#include "core/config_json.h"
#include "core/keep_freed_memory.h"
#include "rl/training_json.h"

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

// The episode of eval.csv's last row (0: none).
int LastEvaluatedEpisode(const std::string& path) {
  std::ifstream in(path);
  std::string row;
  int last = 0;
  std::getline(in, row);  // header
  while (std::getline(in, row))
    if (!row.empty()) last = std::atoi(row.c_str());
  return last;
}

}  // namespace

Status KeepLogRowsUpTo(const std::string& path, int last) {
  std::ifstream in(path);
  if (!in) return Status::Ok();
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (!header && std::atoll(line.c_str()) > last) break;
    header = false;
    kept += line + "\n";
  }
  return WriteFileAtomically(path, kept);
}

Result<TrainingRunResult> RunTraining(const TrainingConfig& config, GridMap map,
                                      const std::string& dir, const TrainingStart& start,
                                      const TrainingRunHooks& hooks) {
  const bool resume = start.resume;
  if (resume && !start.init_policy.empty())
    return Status::InvalidArgument(
        "train: --resume continues a checkpoint; --init-policy starts a new run "
        "from a policy's weights: give one of them");
  const std::string checkpoint = dir + "/checkpoint";
  if (!resume && fs::exists(checkpoint + "/trainer.json"))
    return Status::InvalidArgument(
        dir + ": holds a checkpoint; use --resume to continue it or another --out");
  std::error_code ec;
  fs::create_directories(dir + "/snapshots", ec);
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());

  ConfigureTorchForCpu(start.torch_threads);
  const KeepFreedMemory keep_freed_memory;
  Result<std::unique_ptr<DdqnTrainer>> made = DdqnTrainer::Create(config, std::move(map));
  if (!made.ok()) return made.status();
  DdqnTrainer& trainer = *made.value();
  if (resume) {
    Status st = trainer.LoadCheckpoint(checkpoint);
    if (!st.ok()) return st;
    // Lines written after the checkpoint (a run killed between checkpoints) are played again.
    st = KeepLogRowsUpTo(dir + "/log.csv", trainer.episode() - 1);
    if (st.ok()) st = KeepLogRowsUpTo(dir + "/eval.csv", trainer.episode());
    if (!st.ok()) return st;
  }
  if (!start.init_policy.empty()) {
    Status st = trainer.learner().InitFrom(start.init_policy);
    if (!st.ok()) return Status::InvalidArgument("--init-policy " + st.message());
  }
  Status st = WriteFileAtomically(dir + "/config.json", ToJson(config).dump(1) + "\n");
  if (!st.ok()) return st;

  const bool fresh_log = !resume || !fs::exists(dir + "/log.csv");
  std::ofstream log(dir + "/log.csv", fresh_log ? std::ios::trunc : std::ios::app);
  std::ofstream eval(dir + "/eval.csv", fresh_log ? std::ios::trunc : std::ios::app);
  if (!log || !eval) return Status::IoError(dir + ": cannot write the logs");
  if (fresh_log) {
    log << "episode,return,loss,updates,epsilon,beta,length,fleet_steps,buffer,seconds\n";
    eval << "episode,rmse_100,wrmse_peaks_100,return\n";
  }
  if (hooks.on_start) hooks.on_start(trainer);
  double best_wrmse = BestEvaluatedWrmse(dir + "/eval.csv");
  TrainingRunResult result;
  result.parameters = trainer.learner().parameter_count();
  char line[256];
  // The greedy evaluation due after `done` episodes; false when a stop cut it (no line is
  // written: a resumed run evaluates that episode again first).
  auto evaluate = [&](int done) -> Result<bool> {
    const EvaluationLog v = trainer.Evaluate(hooks.should_stop);
    if (v.stopped) return false;
    std::snprintf(line, sizeof line, "%d,%.6g,%.6g,%.6g\n", done, v.rmse_100, v.wrmse_peaks_100,
                  v.episode_return);
    eval << line << std::flush;
    // Every evaluated network is kept (network only, ~3 MB), and the one with the
    // lowest weighted peak error so far as best.pt (the paper favours peaks, §V-C).
    Status saved = trainer.learner().Save(
        dir + "/snapshots/episode_" + std::to_string(done) + ".pt", /*training_state=*/false);
    if (saved.ok() && v.wrmse_peaks_100 < best_wrmse) {
      best_wrmse = v.wrmse_peaks_100;
      saved = trainer.learner().Save(dir + "/best.pt", /*training_state=*/false);
    }
    if (!saved.ok()) return saved;
    if (hooks.on_evaluation) hooks.on_evaluation(v);
    return true;
  };
  auto checkpoint_now = [&]() -> Status {
    Status saved = trainer.SaveCheckpoint(checkpoint);
    if (saved.ok()) saved = trainer.learner().Save(dir + "/policy.pt", /*training_state=*/false);
    return saved;
  };
  // A run stopped during an evaluation resumes with it.
  if (resume && config.eval_every > 0 && trainer.episode() > 0 &&
      trainer.episode() % config.eval_every == 0 &&
      LastEvaluatedEpisode(dir + "/eval.csv") < trainer.episode()) {
    Result<bool> whole = evaluate(trainer.episode());
    if (!whole.ok()) return whole.status();
    if (!whole.value()) {
      result.stopped = true;
      result.episodes_done = trainer.episode();
      return result;
    }
  }
  while (!trainer.done()) {
    const EpisodeLog e = trainer.RunEpisode();
    std::snprintf(line, sizeof line, "%d,%.6g,%.6g,%d,%.4f,%.4f,%d,%lld,%d,%.1f\n", e.episode,
                  e.episode_return, e.loss, e.updates, e.epsilon, e.beta, e.length,
                  static_cast<long long>(e.fleet_steps), e.buffer_size, e.seconds);
    log << line << std::flush;
    if (hooks.on_episode) hooks.on_episode(e);
    const int done = trainer.episode();
    bool stop = false;
    if (config.eval_every > 0 && done % config.eval_every == 0) {
      Result<bool> whole = evaluate(done);
      if (!whole.ok()) return whole.status();
      stop = !whole.value();
    }
    stop = stop || (!trainer.done() && hooks.should_stop && hooks.should_stop());
    if ((config.checkpoint_every > 0 && done % config.checkpoint_every == 0) || trainer.done() ||
        stop) {
      st = checkpoint_now();
      if (!st.ok()) return st;
    }
    if (stop) {
      result.stopped = true;
      break;
    }
  }
  result.episodes_done = trainer.episode();
  return result;
}

}  // namespace lakewatch
