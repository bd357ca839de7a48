// The trainer.json of a checkpoint, written last so that a checkpoint counts once it is
// there, and read strictly: a damaged file is refused in words, never half-applied.
#include <cstdint>

#include "core/json_reader.h"
#include "rl/training_json.h"

namespace lakewatch {

using nlohmann::json;

json ToJson(const TrainerState& state) {
  return {{"episode", state.episode},
          {"fleet_steps", state.fleet_steps},
          {"rng", state.rng},
          {"config", state.config}};
}

namespace {

Status ReadState(const json& document, TrainerState& state) {
  JsonReader r(document, "");
  LW_RETURN_IF_ERROR(r.ExpectObject());
  for (const char* key : {"episode", "fleet_steps", "rng", "config"})
    if (!document.contains(key)) return Status::InvalidArgument(std::string(key) + ": missing");
  LW_RETURN_IF_ERROR(r.Integer("episode", state.episode, 0, 1000000000));
  LW_RETURN_IF_ERROR(r.Integer("fleet_steps", state.fleet_steps, 0, INT64_MAX));
  const json* rng = r.Find("rng");
  if (!rng->is_array() || rng->size() != 6)
    return Status::InvalidArgument("rng: expected the random generator's 6 state words");
  for (const json& word : *rng) {
    if (!word.is_number_unsigned() && !(word.is_number_integer() && word.get<int64_t>() >= 0))
      return Status::InvalidArgument("rng: expected the random generator's 6 state words");
    state.rng.push_back(word.get<uint64_t>());
  }
  const json* config = r.Find("config");
  if (!config->is_object()) return Status::InvalidArgument("config: expected an object");
  state.config = *config;
  return r.RejectUnknown();
}

}  // namespace

Result<TrainerState> TrainerStateFromJson(const json& document, const std::string& what) {
  TrainerState state;
  const Status st = ReadState(document, state);
  if (!st.ok()) return Status::InvalidArgument(what + ": " + st.message());
  return state;
}

}  // namespace lakewatch
