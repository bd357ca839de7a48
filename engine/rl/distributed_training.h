// Ape-X style distributed training (Horgan et al. 2018) on libtorch's own distributed
// layer (c10d: a TCPStore for rendezvous, ProcessGroupGloo for point-to-point tensors):
// rank 0 is the learner, ranks 1..W-1 are actors.
//   actor i:  plays episodes with its own epsilon_i = 0.4^(1 + 7 i / (N - 1)) and the latest
//             weights it received, computes each transition's TD error with them (its initial
//             priority), and sends the episode to the learner;
//   learner:  owns the prioritized replay and the optimizer, adds what arrives, takes a
//             gradient step per 4 fleet steps' worth of transitions received (the
//             single-process ratio), sends its weights to every actor every K updates, and
//             checkpoints as single-process training does. An actor that dies is reported
//             and the learner goes on with the rest.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"
#include "rl/actor_message.h"
#include "rl/ddqn_trainer.h"

namespace lakewatch {

struct DistributedOptions {
  std::string host = "127.0.0.1";  // the learner's rendezvous address
  int port = 29500;
  int world_size = 2;        // the learner and the actors
  int rank = 0;              // 0: the learner
  int weights_every = 20;    // learner updates between weight broadcasts
  double timeout_s = 120.0;  // rendezvous and each transfer
  // The learner goes on from DIR/checkpoint: network, target and optimizer, the replay,
  // its counters (learner.json) and each actor's episode count, which the actors count
  // on from (told through the rendezvous store).
  bool resume = false;
};

// Parses "HOST:PORT" into options.
Status ParseRendezvous(const std::string& text, DistributedOptions& options);

// A free TCP port on loopback (for a rendezvous on this machine).
Result<int> FreeLoopbackPort();

// Actor i of n (0-based): 0.4^(1 + 7 i / (n - 1)); 0.4 for a single actor.
double ApeXEpsilon(int actor, int actors);

struct LearnerHooks {
  std::function<void(const ActorEpisode&)> on_episode;
  std::function<void(int rank, const std::string& why)> on_actor_lost;
  // Asked between updates; true checkpoints, stops the actors and ends the run early.
  std::function<bool()> should_stop;
};

struct LearnerReport {
  int episodes = 0;  // received, all actors
  std::map<int, int> episodes_by_actor;
  std::map<int, int> latest_weights_version_by_actor;  // as reported in their episodes
  int64_t transitions = 0;
  int64_t fleet_steps = 0;    // environment steps of the episodes received
  double wall_seconds = 0.0;  // from the rendezvous to the stop
  int updates = 0;
  int weights_sent = 0;  // broadcasts
  std::vector<int> lost_actors;
  bool stopped = false;  // should_stop ended it before config.episodes
};

// Runs until config.episodes episodes have arrived (or every actor is gone); writes
// DIR/log.csv (one line per received episode), DIR/policy.pt and DIR/checkpoint/
// (policy.pt, replay.bin, learner.json: counters, each actor's episodes).
Result<LearnerReport> RunLearner(const TrainingConfig& config, GridMap map, const std::string& dir,
                                 const DistributedOptions& options, const LearnerHooks& hooks = {});

struct ActorReport {
  int episodes = 0;
  int weights_received = 0;
};

// Plays until the learner says stop.
Result<ActorReport> RunActor(const TrainingConfig& config, GridMap map,
                             const DistributedOptions& options);

}  // namespace lakewatch
