// The Double DQN learner (paper §IV-B, Eqs. 7-8, Algorithm 1; docs/implementation-notes.md §9): an
// online and a target Dueling Q network, Adam, and the update on a prioritized batch
//   a*  = argmax_a Q_online(o', a)
//   y   = c r + gamma^n (1 - done) Q_target(o', a*)          (c: reward_scale, 1 in the paper;
//                                                            n: n_step, 1 in the paper)
// or, with bootstrap = munchausen (not in the paper), pi = softmax(Q_target / T):
//   y   = c r + alpha clip(T ln pi(a | o), l0, 0)
//           + gamma^n (1 - done) sum_a' pi(a' | o') (Q_target(o', a') - T ln pi(a' | o'))
//   (with n > 1 only the first action's log-policy is added: the others' are not stored)
//   L   = mean_i w_i (y_i - Q_online(o_i, a_i))^2           (w: importance weights)
//   target <- tau online + (1 - tau) target                  (Polyak, tau = 1e-3)
// The reference's two bugs are options, off by default: target_update = none (its
// soft update blends the target with itself) and next_state = corrupted (its
// stored o' is the uint16 overflow of the quantized o: about 1 - o where o > 0).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/observation.h"
#include "rl/policy_header.h"
#include "rl/q_network.h"
#include "rl/replay_buffer.h"

namespace lakewatch {

enum class TargetUpdate { kPolyak, kNone };
// What the target bootstraps on: Double DQN (the paper), or Munchausen DQN (Vieillard,
// Pietquin and Geist, NeurIPS 2020), which adds the scaled log-policy of the action taken
// to the reward and bootstraps on the soft value of the target network's softmax policy.
enum class Bootstrap { kDouble, kMunchausen };
enum class NextStateStorage { kTrue, kCorrupted };

// Process-wide settings that make libtorch fast on this kind of machine (toolchain
// notes): `threads` intra-op threads for torch (one by default: two threads on two busy
// cores can be far slower than one; two pay only on cores left idle) and OpenBLAS on one.
void ConfigureTorchForCpu(int threads = 1);
// torch's intra-op thread count now (what ConfigureTorchForCpu set).
int TorchThreads();

struct LearnerConfig {
  QNetworkSpec network;
  double learning_rate = 1e-4;  // Adam, no weight decay, no clipping (Table 2)
  double gamma = 0.99;
  double tau = 1e-3;
  TargetUpdate target_update = TargetUpdate::kPolyak;
  NextStateStorage next_state = NextStateStorage::kTrue;
  uint64_t seed = 0;  // torch's generator, for the initial weights
  // Rewards are multiplied by this in the target, y = scale r + gamma ..., so Q is in
  // scaled units. It does not change which action is best; 1 is the paper. R2's rewards
  // of 10-100 a step make Q ~ 1e3, far from where the network's outputs start.
  double reward_scale = 1.0;
  // n-step returns: transitions carry r_t + gamma r_t+1 + ... + gamma^(n-1) r_t+n-1 and
  // o_t+n, and the target bootstraps with gamma^n (1: the paper's one-step target).
  int n_step = 1;
  Bootstrap bootstrap = Bootstrap::kDouble;
  // Munchausen only, the values of its paper (in Q units: with reward_scale 0.01 the
  // bundled policies' Q values are about 1-12 and the best action leads the next by ~0.05).
  double munchausen_temperature = 0.03;  // T of pi = softmax(Q_target / T)
  double munchausen_alpha = 0.9;         // weight of the log-policy bonus
  double munchausen_clip = -1.0;         // l0: the bonus T ln pi is clipped to [l0, 0]
};

class DdqnLearner {
 public:
  static Result<std::unique_ptr<DdqnLearner>> Create(const LearnerConfig& config,
                                                     const GridMap& map);
  ~DdqnLearner();

  // An observation as the network stores and reads it (foveated or map-fixed form).
  CompactObservation Encode(const Observation& o) const;

  // Q values of the online network, no gradient. One row per observation.
  std::vector<QValues> Q(const std::vector<const Observation*>& observations);
  std::vector<QValues> Q(const std::vector<const CompactObservation*>& observations);

  struct UpdateResult {
    double loss = 0.0;
    std::vector<double> td_errors;  // y - Q(o, a), for the priorities
  };
  UpdateResult Update(const std::vector<Transition>& batch, const std::vector<double>& weights);

  // The targets y of a batch (learner.bootstrap), and the target network's Q values, without
  // changing anything (for inspection and tests).
  std::vector<double> Targets(const std::vector<Transition>& batch);
  std::vector<QValues> TargetQ(const std::vector<const CompactObservation*>& observations);

  // Atomic (temporary file + rename). The file records the architecture and map size;
  // Load refuses a file whose record differs, naming both.
  // With training_state, the target network and Adam's moments are saved too (4x the
  // size; for checkpoints); without, only the online network (for a policy to ship).
  Status Save(const std::string& path, bool training_state = true) const;
  Status Load(const std::string& path);
  // The start of a new run (train --init-policy): Load, except that a "foveated" network may
  // start a "foveated-sigma" one: every weight is copied and conv1's weights on the
  // uncertainty planes start at zero, so the new network's Q values are the old one's until
  // it learns to read them.
  Status InitFrom(const std::string& path);
  // Whether InitFrom widens a policy of `header` into a network of `spec`.
  static bool Widens(const PolicyHeader& header, const QNetworkSpec& spec) {
    return header.architecture == "foveated" && spec.reads_uncertainty();
  }

  int64_t parameter_count() const;

  // The online network's parameters as one flat vector (for sending to actors), and
  // the reverse: both the online and the target network take them.
  std::vector<float> FlatParameters() const;
  void SetFlatParameters(const std::vector<float>& flat);
  // y - Q(o, a) of each transition, changing nothing (an actor's initial priorities).
  std::vector<double> TdErrors(const std::vector<Transition>& batch);

  // A learner for a saved policy: its architecture is read from the file, the map's
  // size must match. The message names the file and what did not match.
  // The observation channel it was trained on comes with it, and the views of the grid it was
  // trained through (ReadTrainedSettings).
  static Result<std::unique_ptr<DdqnLearner>> FromPolicyFile(const std::string& path,
                                                             const GridMap& map);
  const LearnerConfig& config() const { return config_; }
  // The channel a loaded policy must be fed, whatever the episode's config says; none for a
  // network in training (it is fed the episode's).
  std::optional<KnowledgeChannel> trained_channel() const { return trained_channel_; }
  // The views of the grid a loaded policy plans through by default (DdqnPlanner); 1 for a
  // network in training.
  int trained_views() const { return trained_views_; }

 private:
  DdqnLearner(const LearnerConfig& config, const GridMap& map);
  UpdateResult Update(const std::vector<Transition>& batch, const std::vector<double>& weights,
                      bool learn);
  struct Impl;
  LearnerConfig config_;
  GridMap map_;
  std::optional<KnowledgeChannel> trained_channel_;
  int trained_views_ = 1;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lakewatch
