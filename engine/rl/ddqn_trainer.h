// The Double DQN training loop (paper Algorithm 1; docs/implementation-notes.md §9), steppable one
// episode at a time so that the CLI and the server drive the same code:
//   for each episode: reset (SDs drawn in [0.005, 0.5]); until every agent is done:
//     epsilon-greedy (one draw per fleet step, or per agent), no-go-back + AMask;
//     step; store (o, a, r, o', done) for every agent active at the step's start;
//     every 4 fleet steps, once 100 episodes are done: sample 128 by priority,
//     update, reprioritize.
//   epsilon: linear 1 -> 0.05 over the first 33% of episodes; beta: 0.4 -> 1 over
//   the first 90% (the reference) or constant 0.6 (the paper).
// A log line per episode (return, loss, epsilon, beta, length), a greedy evaluation
// on fixed seeds every eval_every episodes, and checkpoints (network, optimizer,
// replay buffer, RNG and counters) written atomically, from which Resume continues
// exactly as if never stopped.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/grid_symmetry.h"
#include "core/scenario.h"
#include "rl/ddqn_learner.h"
#include "rl/replay_buffer.h"

namespace lakewatch {

enum class BetaSchedule { kAnnealed, kConstant };
enum class ExplorationDraw { kPerFleetStep, kPerAgent };

// Training on many lakes (the map-agnostic network only): each episode draws its lake
// and its fleet size from its own stream (seed, episode), so a resumed run draws the same.
// Inactive (the default): every episode on the environment's map with its fleet. Each
// episode starts from its lake's launch cells (deployment "fixed"; "area" around them for a
// fleet larger than they are); everything else is the environment's.
struct LakeMix {
  std::vector<std::string> maps;       // built-in map names, drawn uniformly
  double generated_fraction = 0.0;     // the share of episodes on a generated lake
  uint32_t generated_count = 100000;   // generated lakes are lake-0 .. lake-(count - 1)
  double pond_fraction = 0.0;          // of those, the share drawn as ponds (pond-0 ..)
  int min_agents = 0, max_agents = 0;  // fleet size, uniform in [min, max]; 0: the environment's
  bool active() const { return !maps.empty() || generated_fraction > 0.0; }
};

struct TrainingConfig {
  EnvironmentConfig environment;  // training: random SDs, within-fleet collisions, 10 max
  LearnerConfig learner;
  ReplayConfig replay;
  int episodes = 60000;  // the reference's (the paper says 1e5)
  int batch_size = 128;
  int train_every = 4;        // fleet steps between gradient steps
  int learning_starts = 100;  // episodes before the first update
  double epsilon_start = 1.0, epsilon_end = 0.05, epsilon_fraction = 0.33;
  BetaSchedule beta = BetaSchedule::kAnnealed;
  double beta_start = 0.4, beta_end = 1.0, beta_fraction = 0.9, beta_constant = 0.6;
  ExplorationDraw exploration = ExplorationDraw::kPerFleetStep;
  // Each episode played through one of the first k views of the grid (grid_symmetry.h),
  // drawn per episode: the network reads g o, its action g a is stored, and the fleet moves
  // by a. A lake seen through g is another lake with the same dynamics, so k = 8 teaches
  // Q(o, a) = Q(g o, g a), which planning through views (--symmetries) then averages.
  // 1: off; 4 or 8 only for a map-agnostic network.
  int grid_views = 1;
  int eval_every = 500;  // episodes between greedy evaluations (0: never)
  int eval_episodes = 10;
  uint64_t eval_seed = 1000003;  // evaluation episodes never seen in training
  std::vector<double> eval_sds = {0.007, 0.020, 0.056, 0.091};  // combination 1
  int checkpoint_every = 500;  // episodes between checkpoints (0: only at the end)
  LakeMix lakes;
};

struct EpisodeLog {
  int episode = 0;
  double episode_return = 0.0;  // sum over steps of the mean reward over agents
  double loss = 0.0;            // mean over the episode's updates (0 if none)
  int updates = 0;
  double epsilon = 0.0, beta = 0.0;
  int length = 0;
  int64_t fleet_steps = 0;
  int buffer_size = 0;
  double seconds = 0.0;  // wall time since training started (this process)
};

struct EvaluationLog {
  int episode = 0;
  double rmse_100 = 0.0, wrmse_peaks_100 = 0.0, episode_return = 0.0;
  bool stopped = false;  // should_stop ended it part way: its figures are not an evaluation
};

// beta of the prioritized replay at `progress` = episodes done / episodes in [0, 1]:
// constant, or annealed from beta_start to beta_end over the first beta_fraction.
double ScheduledBeta(const TrainingConfig& config, double progress);

// One Double DQN gradient step on a prioritized batch from `buffer`, whose sampled
// priorities are then updated from the TD errors (single-process and Ape-X learners).
DdqnLearner::UpdateResult TrainOnReplay(DdqnLearner& learner, ReplayBuffer& buffer, int batch_size,
                                        double beta, Rng& rng);

class DdqnTrainer {
 public:
  static Result<std::unique_ptr<DdqnTrainer>> Create(const TrainingConfig& config, GridMap map);
  ~DdqnTrainer();

  bool done() const { return episode_ >= config_.episodes; }
  int episode() const { return episode_; }
  EpisodeLog RunEpisode();
  // Greedy, on eval_episodes fixed episodes of eval_seed; `should_stop` is asked between
  // them (a stop asked of a long evaluation ends it within an episode).
  EvaluationLog Evaluate(const std::function<bool()>& should_stop = {});
  // The lake and fleet size episode `index` trains on (the environment's when no mix).
  struct EpisodeSetting {
    std::string map;
    int agents = 0;
  };
  EpisodeSetting SettingOf(uint64_t index) const;
  // The view of the grid episode `index` is played through (TrainingConfig::grid_views;
  // the identity when it is 1), drawn from the episode's own stream.
  GridSymmetry ViewOf(uint64_t index) const;

  // A checkpoint: the learner, replay buffer and trainer state, each written atomically.
  Status SaveCheckpoint(const std::string& dir) const;
  Status LoadCheckpoint(const std::string& dir);

  DdqnLearner& learner() { return *learner_; }
  const TrainingConfig& config() const { return config_; }
  double epsilon() const;
  double beta() const;

  // As an Ape-X actor (distributed_training.h): transitions go to `sink` instead of the
  // replay buffer, no gradient step is taken, and epsilon is fixed. The episode seeds
  // come from `seed_offset` + the episode count, so that actors play different episodes;
  // a resumed actor counts on from `first_episode` (what the learner had from it).
  void BecomeActor(std::function<void(Transition)> sink, double fixed_epsilon, uint64_t seed_offset,
                   int first_episode = 0);

 private:
  DdqnTrainer(const TrainingConfig& config, Scenario scenario);
  // The scenario of the next episode: the environment's, or one drawn from the lake mix.
  const Scenario& ScenarioFor(uint64_t index);
  Result<Scenario> MakeScenario(const EpisodeSetting& setting) const;
  TrainingConfig config_;
  Scenario scenario_;
  std::unique_ptr<Scenario> drawn_;  // the lake mix's scenario of the episode being played
  std::map<std::string, GridMap> builtin_maps_;
  std::shared_ptr<DdqnLearner> learner_;
  std::unique_ptr<ReplayBuffer> buffer_;
  std::unique_ptr<Episode> episode_state_;
  Rng rng_;
  int episode_ = 0;
  int64_t fleet_steps_ = 0;
  double started_ = 0.0;
  std::function<void(Transition)> sink_;  // set: an actor
  double fixed_epsilon_ = -1.0;
  uint64_t seed_offset_ = 0;
};

}  // namespace lakewatch
