// Training configs as JSON (configs/train/*.json and the config.json beside every run):
// read strictly, every bad key or value named by its path.
#include "rl/training_json.h"

#include <array>
#include <cstdint>
#include <string>

#include "core/config_json.h"
#include "core/json_reader.h"

namespace lakewatch {

namespace {

using nlohmann::json;

constexpr std::array<EnumName<TargetUpdate>, 2> kTargetUpdateNames = {
    {{TargetUpdate::kPolyak, "polyak"}, {TargetUpdate::kNone, "none"}}};
constexpr std::array<EnumName<Bootstrap>, 2> kBootstrapNames = {
    {{Bootstrap::kDouble, "double"}, {Bootstrap::kMunchausen, "munchausen"}}};
constexpr std::array<EnumName<NextStateStorage>, 2> kNextStateNames = {
    {{NextStateStorage::kTrue, "true"}, {NextStateStorage::kCorrupted, "corrupted"}}};
constexpr std::array<EnumName<PriorityForm>, 2> kPriorityNames = {
    {{PriorityForm::kSquaredError, "squared_error"},
     {PriorityForm::kAbsoluteError, "absolute_error"}}};
constexpr std::array<EnumName<BetaSchedule>, 2> kBetaNames = {
    {{BetaSchedule::kAnnealed, "annealed"}, {BetaSchedule::kConstant, "constant"}}};
constexpr std::array<EnumName<ExplorationDraw>, 2> kExplorationNames = {
    {{ExplorationDraw::kPerFleetStep, "per_fleet_step"},
     {ExplorationDraw::kPerAgent, "per_agent"}}};

}  // namespace

Status ApplyTrainingJson(const json& j, TrainingConfig& c) {
  JsonReader top(j, "");
  LW_RETURN_IF_ERROR(top.ExpectObject());
  if (const json* env = top.Find("environment")) {
    Status st = ApplyJson(*env, c.environment);
    // The environment's reader names keys from its own top: prefix its section.
    if (!st.ok()) return Status::InvalidArgument("environment." + st.message());
  }
  const json* section = nullptr;
  LW_RETURN_IF_ERROR(top.Object("network", section));
  if (section) {
    JsonReader r(*section, "network");
    LW_RETURN_IF_ERROR(r.String("architecture", c.learner.network.architecture));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
    QNetworkSpec spec = c.learner.network;
    spec.rows = spec.cols = 58;
    LW_RETURN_IF_ERROR(spec.Validate());
  }
  LW_RETURN_IF_ERROR(top.Object("learner", section));
  if (section) {
    JsonReader r(*section, "learner");
    LearnerConfig& l = c.learner;
    LW_RETURN_IF_ERROR(r.Integer("n_step", l.n_step, 1, 100));
    LW_RETURN_IF_ERROR(r.Number("reward_scale", l.reward_scale, 1e-9, 1e9));
    LW_RETURN_IF_ERROR(r.Number("learning_rate", l.learning_rate, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("gamma", l.gamma, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("tau", l.tau, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Integer("seed", l.seed, 0, 1000000000000000000));
    LW_RETURN_IF_ERROR(r.Enum("target_update", l.target_update, kTargetUpdateNames));
    LW_RETURN_IF_ERROR(r.Enum("next_state", l.next_state, kNextStateNames));
    LW_RETURN_IF_ERROR(r.Enum("bootstrap", l.bootstrap, kBootstrapNames));
    LW_RETURN_IF_ERROR(r.Number("munchausen_temperature", l.munchausen_temperature, 1e-6, 100.0));
    LW_RETURN_IF_ERROR(r.Number("munchausen_alpha", l.munchausen_alpha, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("munchausen_clip", l.munchausen_clip, -1e6, 0.0));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Object("replay", section));
  if (section) {
    JsonReader r(*section, "replay");
    LW_RETURN_IF_ERROR(r.Integer("capacity", c.replay.capacity, 1, 20000000));
    LW_RETURN_IF_ERROR(r.Number("alpha", c.replay.alpha, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Enum("priority", c.replay.priority, kPriorityNames));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Integer("episodes", c.episodes, 1, 100000000));
  LW_RETURN_IF_ERROR(top.Integer("batch_size", c.batch_size, 1, 4096));
  LW_RETURN_IF_ERROR(top.Integer("train_every", c.train_every, 1, 1000000));
  LW_RETURN_IF_ERROR(top.Integer("learning_starts", c.learning_starts, 0, 100000000));
  LW_RETURN_IF_ERROR(top.Integer("checkpoint_every", c.checkpoint_every, 0, 100000000));
  LW_RETURN_IF_ERROR(top.Object("epsilon", section));
  if (section) {
    JsonReader r(*section, "epsilon");
    LW_RETURN_IF_ERROR(r.Number("start", c.epsilon_start, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("end", c.epsilon_end, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("fraction", c.epsilon_fraction, 1e-9, 1.0));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Object("beta", section));
  if (section) {
    JsonReader r(*section, "beta");
    LW_RETURN_IF_ERROR(r.Enum("schedule", c.beta, kBetaNames));
    LW_RETURN_IF_ERROR(r.Number("start", c.beta_start, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("end", c.beta_end, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("fraction", c.beta_fraction, 1e-9, 1.0));
    LW_RETURN_IF_ERROR(r.Number("constant", c.beta_constant, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Enum("exploration", c.exploration, kExplorationNames));
  LW_RETURN_IF_ERROR(top.Integer("grid_views", c.grid_views, 1, 8));
  if (c.grid_views != 1 && c.grid_views != 4 && c.grid_views != 8)
    return Status::InvalidArgument("grid_views: expected 1, 4 or 8 views of the grid, got " +
                                   std::to_string(c.grid_views));
  LW_RETURN_IF_ERROR(top.Object("lakes", section));
  if (section) {
    JsonReader r(*section, "lakes");
    LW_RETURN_IF_ERROR(r.Strings("maps", c.lakes.maps));
    LW_RETURN_IF_ERROR(r.Number("generated_fraction", c.lakes.generated_fraction, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Integer("generated_count", c.lakes.generated_count, 1, 4294967295));
    LW_RETURN_IF_ERROR(r.Number("pond_fraction", c.lakes.pond_fraction, 0.0, 1.0));
    if (const json* a = r.Find("agents")) {
      if (!a->is_array() || a->size() != 2 || !(*a)[0].is_number_integer() ||
          !(*a)[1].is_number_integer() || (*a)[0].get<int64_t>() < 1 ||
          (*a)[1].get<int64_t>() > 64 || (*a)[0].get<int64_t>() > (*a)[1].get<int64_t>())
        return Status::InvalidArgument(
            "lakes.agents: expected [min, max] fleet sizes, 1 <= min <= max <= 64");
      c.lakes.min_agents = (*a)[0].get<int>();
      c.lakes.max_agents = (*a)[1].get<int>();
    }
    LW_RETURN_IF_ERROR(r.RejectUnknown());
    if (!c.lakes.maps.empty() && c.lakes.generated_fraction >= 1.0)
      return Status::InvalidArgument(
          "lakes: generated_fraction 1 leaves no episode for lakes.maps");
  }
  LW_RETURN_IF_ERROR(top.Object("eval", section));
  if (section) {
    JsonReader r(*section, "eval");
    LW_RETURN_IF_ERROR(r.Integer("every", c.eval_every, 0, 100000000));
    LW_RETURN_IF_ERROR(r.Integer("episodes", c.eval_episodes, 1, 1000000));
    LW_RETURN_IF_ERROR(r.Integer("seed", c.eval_seed, 0, 1000000000000000000));
    if (const json* sds = r.Find("sds")) {
      if (!sds->is_array() || sds->empty())
        return Status::InvalidArgument("eval.sds: expected SDs");
      c.eval_sds.clear();
      for (const json& sd : *sds) {
        if (!sd.is_number()) return Status::InvalidArgument("eval.sds: expected SDs");
        c.eval_sds.push_back(sd.get<double>());
      }
    }
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  return top.RejectUnknown();
}

json ToJson(const TrainingConfig& c) {
  json out = {
      {"environment", ToJson(c.environment)},
      {"network", {{"architecture", c.learner.network.architecture}}},
      {"learner",
       {{"learning_rate", c.learner.learning_rate},
        {"gamma", c.learner.gamma},
        {"tau", c.learner.tau},
        {"target_update", NameOf(c.learner.target_update, kTargetUpdateNames)},
        {"next_state", NameOf(c.learner.next_state, kNextStateNames)},
        {"seed", c.learner.seed},
        {"reward_scale", c.learner.reward_scale},
        {"n_step", c.learner.n_step},
        {"bootstrap", NameOf(c.learner.bootstrap, kBootstrapNames)},
        {"munchausen_temperature", c.learner.munchausen_temperature},
        {"munchausen_alpha", c.learner.munchausen_alpha},
        {"munchausen_clip", c.learner.munchausen_clip}}},
      {"replay",
       {{"capacity", c.replay.capacity},
        {"alpha", c.replay.alpha},
        {"priority", NameOf(c.replay.priority, kPriorityNames)}}},
      {"episodes", c.episodes},
      {"batch_size", c.batch_size},
      {"train_every", c.train_every},
      {"learning_starts", c.learning_starts},
      {"epsilon",
       {{"start", c.epsilon_start}, {"end", c.epsilon_end}, {"fraction", c.epsilon_fraction}}},
      {"beta",
       {{"schedule", NameOf(c.beta, kBetaNames)},
        {"start", c.beta_start},
        {"end", c.beta_end},
        {"fraction", c.beta_fraction},
        {"constant", c.beta_constant}}},
      {"exploration", NameOf(c.exploration, kExplorationNames)},
      {"eval",
       {{"every", c.eval_every},
        {"episodes", c.eval_episodes},
        {"seed", c.eval_seed},
        {"sds", c.eval_sds}}},
      {"checkpoint_every", c.checkpoint_every},
      {"lakes",
       {{"maps", c.lakes.maps},
        {"generated_fraction", c.lakes.generated_fraction},
        {"generated_count", c.lakes.generated_count}}}};
  // Absent: each episode's fleet is the environment's.
  if (c.lakes.min_agents > 0) out["lakes"]["agents"] = {c.lakes.min_agents, c.lakes.max_agents};
  // Absent: no ponds (so the configs of runs made before ponds read back the same).
  if (c.lakes.pond_fraction > 0.0) out["lakes"]["pond_fraction"] = c.lakes.pond_fraction;
  // Absent: one view (so the configs of runs made before views read back the same).
  if (c.grid_views > 1) out["grid_views"] = c.grid_views;
  return out;
}

}  // namespace lakewatch
