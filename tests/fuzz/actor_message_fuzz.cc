// The bytes an Ape-X actor sends its learner: decoded without reading past the end; a
// message that decodes encodes back to the same bytes.
#include "fuzz/fuzz_target.h"
#include "rl/actor_message.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes = fuzz::Text(data, size);
  Result<ActorEpisode> episode = DecodeActorEpisode(bytes);
  if (!episode.ok()) return 0;
  fuzz::Require(episode.value().transitions.size() == episode.value().td_errors.size(),
                "a TD error per transition");
  fuzz::Require(EncodeActorEpisode(episode.value()) == bytes, "a message encodes back the same");
  return 0;
}
