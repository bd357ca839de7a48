// A training checkpoint's files: trainer.json (the first byte 0) or replay.bin (else), read
// back by `train --resume`. A replay buffer that is accepted can be sampled and grown.
#include "core/json_file.h"
#include "core/rng.h"
#include "fuzz/fuzz_target.h"
#include "rl/replay_buffer.h"
#include "rl/training_json.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string bytes = fuzz::Text(data + 1, size - 1);
  if (data[0] == 0) {
    Result<nlohmann::json> parsed = ParseJson(bytes, "fuzz");
    if (!parsed.ok()) return 0;
    Result<TrainerState> state = TrainerStateFromJson(parsed.value(), "trainer.json");
    if (state.ok()) {
      fuzz::Require(state.value().rng.size() == 6, "a state has the generator's words");
      Rng rng(1);
      rng.Restore(state.value().rng);
    }
    return 0;
  }
  ReplayConfig config;
  config.capacity = 8;
  ReplayBuffer buffer(config, 3, 2);
  if (!buffer.Deserialize(bytes).ok()) return 0;
  fuzz::Require(buffer.size() >= 0 && buffer.size() <= config.capacity, "the size fits");
  if (buffer.size() > 0) {
    Rng rng(7);
    (void)buffer.Sample(4, 0.5, rng);
  }
  return 0;
}
