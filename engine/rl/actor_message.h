// What an Ape-X actor sends its learner after each episode: the episode's transitions
// with the TD errors the actor computed for them (their initial priorities), and the
// episode's return and length. Encoded as bytes for the wire (c10d send of a uint8
// tensor); the encoding is the compact observation itself, 2 bytes per mapped value.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "rl/replay_buffer.h"

namespace lakewatch {

struct ActorEpisode {
  int actor = 0;    // the actor's rank
  int episode = 0;  // the actor's own episode count
  double episode_return = 0.0;
  int length = 0;
  int weights_version = 0;  // the version of the learner's weights it played with
  std::vector<Transition> transitions;
  std::vector<double> td_errors;  // one per transition
};

std::string EncodeActorEpisode(const ActorEpisode& e);
// Refuses truncated or inconsistent bytes with a message (never reads past the end).
Result<ActorEpisode> DecodeActorEpisode(const std::string& bytes);

}  // namespace lakewatch
