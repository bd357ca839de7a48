#include "core/config.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/config_json.h"
#include "core/json_file.h"
#include "core/json_reader.h"

namespace lakewatch {

namespace {

using nlohmann::json;

constexpr std::array<EnumName<Deployment>, 4> kDeploymentNames = {
    {{Deployment::kFixed, "fixed"},
     {Deployment::kAssigned, "assigned"},
     {Deployment::kArea, "area"},
     {Deployment::kRandom, "random"}}};
constexpr std::array<EnumName<SensorNoise>, 2> kNoiseNames = {
    {{SensorNoise::kGaussian, "gaussian"}, {SensorNoise::kUniform, "uniform"}}};
constexpr std::array<EnumName<SdDraw>, 3> kSdDrawNames = {
    {{SdDraw::kUniform, "uniform"},
     {SdDraw::kLogUniform, "log_uniform"},
     {SdDraw::kUniformOrLogUniform, "uniform_or_log_uniform"}}};
constexpr std::array<EnumName<HyperparameterFit>, 3> kFitNames = {
    {{HyperparameterFit::kReference, "reference"},
     {HyperparameterFit::kExact, "exact"},
     {HyperparameterFit::kFixed, "fixed"}}};
constexpr std::array<EnumName<Precision>, 2> kPrecisionNames = {
    {{Precision::kFloat32, "float32"}, {Precision::kFloat64, "float64"}}};
constexpr std::array<EnumName<SampleRule>, 2> kSampleRuleNames = {
    {{SampleRule::kLowestVariance, "lowest_variance"}, {SampleRule::kPrecision, "precision"}}};
constexpr std::array<EnumName<GpBackend>, 3> kBackendNames = {
    {{GpBackend::kAuto, "auto"}, {GpBackend::kExact, "exact"}, {GpBackend::kSparse, "sparse"}}};
constexpr std::array<EnumName<KnowledgeChannel>, 2> kChannelNames = {
    {{KnowledgeChannel::kKnowledge, "knowledge"}, {KnowledgeChannel::kUncertainty, "uncertainty"}}};
constexpr std::array<EnumName<AgentKnowledge>, 2> kAgentKnowledgeNames = {
    {{AgentKnowledge::kLinear, "linear"}, {AgentKnowledge::kInverse, "inverse"}}};
constexpr std::array<EnumName<ShareWeights>, 3> kShareNames = {
    {{ShareWeights::kInverseSd, "inverse_sd"},
     {ShareWeights::kPaperEq10, "paper_eq10"},
     {ShareWeights::kCount, "count"}}};
constexpr std::array<EnumName<KnowledgeWeight>, 2> kKnowledgeWeightNames = {
    {{KnowledgeWeight::kReference, "reference"}, {KnowledgeWeight::kPaperEq13, "paper_eq13"}}};
constexpr std::array<EnumName<PeakError>, 2> kPeakNames = {
    {{PeakError::kWeighted, "weighted"}, {PeakError::kPaper, "paper"}}};

Status ApplyGroundTruth(const json& j, GroundTruthConfig& c, const std::string& path) {
  JsonReader r(j, path);
  LW_RETURN_IF_ERROR(r.Integer("max_peaks", c.max_peaks, 1, 64));
  if (const json* v = r.Find("c_range")) {
    const std::string key = r.KeyPath("c_range");
    if (v->is_string() && *v == "reference") {
      c.c_min = 5.0, c.c_max = 15.0;
    } else if (v->is_string() && *v == "paper") {
      c.c_min = 0.5, c.c_max = 1.5;
    } else if (v->is_array() && v->size() == 2 && (*v)[0].is_number() && (*v)[1].is_number()) {
      const double lo = (*v)[0].get<double>(), hi = (*v)[1].get<double>();
      if (!(lo > 0.0 && hi >= lo && hi < 1e6))
        return Status::InvalidArgument(key + ": needs 0 < lo <= hi");
      c.c_min = lo, c.c_max = hi;
    } else {
      return Status::InvalidArgument(key + ": expected \"reference\", \"paper\" or [lo, hi]");
    }
  }
  return r.RejectUnknown();
}

Status ApplyFleet(const json& j, FleetConfig& c, const std::string& path) {
  JsonReader r(j, path);
  if (const json* v = r.Find("sensor_sds")) {
    const std::string key = r.KeyPath("sensor_sds");
    if (v->is_string() && *v == "random") {
      c.random_sds = true;
    } else if (v->is_array() && !v->empty()) {
      std::vector<double> sds;
      for (const json& x : *v) {
        if (!x.is_number()) return Status::InvalidArgument(key + ": expected numbers");
        sds.push_back(x.get<double>());
      }
      c.sensor_sds = sds;
      c.random_sds = false;
    } else {
      return Status::InvalidArgument(key + ": expected a non-empty array of SDs or \"random\"");
    }
  }
  if (const json* v = r.Find("num_agents")) {
    // With random SDs it sets how many agents draw an SD; with explicit SDs it must agree.
    const std::string key = r.KeyPath("num_agents");
    if (!v->is_number_integer() || v->get<int>() < 1 || v->get<int>() > 64)
      return Status::InvalidArgument(key + ": expected an integer in [1, 64]");
    const int n = v->get<int>();
    if (c.random_sds) {
      c.sensor_sds.assign(n, 0.5 * (c.sd_min + c.sd_max));
    } else if (n != static_cast<int>(c.sensor_sds.size())) {
      return Status::InvalidArgument(key + ": " + std::to_string(n) + " does not match the " +
                                     std::to_string(c.sensor_sds.size()) +
                                     " SDs of fleet.sensor_sds");
    }
  }
  LW_RETURN_IF_ERROR(r.Enum("sensor_noise", c.sensor_noise, kNoiseNames));
  LW_RETURN_IF_ERROR(r.Number("sd_min", c.sd_min, 1e-6, 10.0));
  LW_RETURN_IF_ERROR(r.Number("sd_max", c.sd_max, 1e-6, 10.0));
  LW_RETURN_IF_ERROR(r.Enum("sd_draw", c.sd_draw, kSdDrawNames));
  LW_RETURN_IF_ERROR(r.Number("sd_log_uniform_share", c.sd_log_uniform_share, 0.0, 1.0));
  LW_RETURN_IF_ERROR(r.Integer("movement_length", c.movement_length, 1, 100));
  LW_RETURN_IF_ERROR(r.Number("budget", c.budget, 0.0, 1e6));
  LW_RETURN_IF_ERROR(r.Integer("influence_radius", c.influence_radius, 0, 100));
  LW_RETURN_IF_ERROR(r.Enum("deployment", c.deployment, kDeploymentNames));
  if (const json* v = r.Find("deployment_cells")) {
    const std::string key = r.KeyPath("deployment_cells");
    if (!v->is_array()) return Status::InvalidArgument(key + ": expected an array of [row, col]");
    c.deployment_cells.clear();
    for (size_t i = 0; i < v->size(); ++i) {
      Cell cell;
      LW_RETURN_IF_ERROR(ReadCell((*v)[i], key + "[" + std::to_string(i) + "]", cell));
      c.deployment_cells.push_back(cell);
    }
  }
  LW_RETURN_IF_ERROR(r.Bool("collisions_within_fleet", c.collisions_within_fleet));
  LW_RETURN_IF_ERROR(r.Integer("max_collisions", c.max_collisions, 0, 1000000));
  LW_RETURN_IF_ERROR(r.Bool("full_action_mask", c.full_action_mask));
  return r.RejectUnknown();
}

Status ApplyGp(const json& j, GpConfig& c, const std::string& path) {
  JsonReader r(j, path);
  LW_RETURN_IF_ERROR(r.Number("length_scale_min", c.length_scale_min, 1e-3, 1e4));
  LW_RETURN_IF_ERROR(r.Number("length_scale_max", c.length_scale_max, 1e-3, 1e4));
  LW_RETURN_IF_ERROR(
      r.Number("length_scale_init", c.length_scale_init, c.length_scale_min, c.length_scale_max));
  LW_RETURN_IF_ERROR(r.Number("output_scale_min", c.output_scale_min, 1e-8, 1e4));
  LW_RETURN_IF_ERROR(r.Number("output_scale_max", c.output_scale_max, 1e-8, 1e4));
  LW_RETURN_IF_ERROR(r.Number("output_scale_init", c.output_scale_init, 1e-8, 1e4));
  LW_RETURN_IF_ERROR(r.Enum("fit", c.fit, kFitNames));
  LW_RETURN_IF_ERROR(r.Number("adam_lr", c.adam_lr, 1e-8, 10.0));
  LW_RETURN_IF_ERROR(r.Integer("max_iterations", c.max_iterations, 1, 10000));
  LW_RETURN_IF_ERROR(r.Number("stop_tolerance", c.stop_tolerance, 0.0, 1e3));
  LW_RETURN_IF_ERROR(r.Number("uncertainty_scale", c.uncertainty_scale, 1e-6, 1e3));
  LW_RETURN_IF_ERROR(r.Number("variance_floor", c.variance_floor, 0.0, 1.0));
  LW_RETURN_IF_ERROR(r.Enum("precision", c.precision, kPrecisionNames));
  LW_RETURN_IF_ERROR(r.Enum("sample_rule", c.sample_rule, kSampleRuleNames));
  LW_RETURN_IF_ERROR(r.Integer("refit_every", c.refit_every, 0, 1000000));
  LW_RETURN_IF_ERROR(r.Enum("backend", c.backend, kBackendNames));
  LW_RETURN_IF_ERROR(r.Integer("inducing_points", c.inducing_points, 1, 4000));
  LW_RETURN_IF_ERROR(r.Integer("fit_samples", c.fit_samples, 16, 4000));
  return r.RejectUnknown();
}

Status ApplyObservation(const json& j, ObservationConfig& c, const std::string& path) {
  JsonReader r(j, path);
  LW_RETURN_IF_ERROR(r.Enum("channel", c.channel, kChannelNames));
  LW_RETURN_IF_ERROR(r.Enum("agent_knowledge", c.agent_knowledge, kAgentKnowledgeNames));
  return r.RejectUnknown();
}

Status ApplyReward(const json& j, RewardConfig& c, const std::string& path) {
  JsonReader r(j, path);
  LW_RETURN_IF_ERROR(r.Number("c1", c.c1, -1e6, 1e6));
  LW_RETURN_IF_ERROR(r.Number("c2", c.c2, -1e6, 1e6));
  LW_RETURN_IF_ERROR(r.Number("c2_sd_cutoff", c.c2_sd_cutoff, 0.0, 10.0));
  LW_RETURN_IF_ERROR(r.Number("c3", c.c3, -1e6, 1e6));
  LW_RETURN_IF_ERROR(r.Number("error_weight", c.error_weight, 0.0, 1e6));
  LW_RETURN_IF_ERROR(r.Number("error_peak_weight", c.error_peak_weight, 0.0, 1e6));
  LW_RETURN_IF_ERROR(r.Enum("share_weights", c.share_weights, kShareNames));
  LW_RETURN_IF_ERROR(r.Enum("knowledge_weight", c.knowledge_weight, kKnowledgeWeightNames));
  LW_RETURN_IF_ERROR(r.Bool("knowledge_term", c.knowledge_term));
  LW_RETURN_IF_ERROR(r.Number("collision_reward", c.collision_reward, -1e6, 1e6));
  return r.RejectUnknown();
}

Status ApplyMetrics(const json& j, MetricsConfig& c, const std::string& path) {
  JsonReader r(j, path);
  LW_RETURN_IF_ERROR(r.Enum("peak_error", c.peak_error, kPeakNames));
  LW_RETURN_IF_ERROR(r.Number("peak_threshold", c.peak_threshold, 0.0, 1.0));
  return r.RejectUnknown();
}

constexpr std::array<EnumName<PsoVelocity>, 2> kPsoVelocityNames = {
    {{PsoVelocity::kPaper, "paper"}, {PsoVelocity::kHead, "head"}}};

Status ParseCoefficients(const json* v, const std::string& key, std::vector<double>& out) {
  if (!v) return Status::Ok();
  if (!v->is_array() || v->size() != 4)
    return Status::InvalidArgument(key + ": expected 4 coefficients [c1, c2, c3, c4]");
  std::vector<double> c;
  for (const json& x : *v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()) || std::abs(x.get<double>()) > 1e3)
      return Status::InvalidArgument(key + ": expected numbers in [-1000, 1000]");
    c.push_back(x.get<double>());
  }
  out = c;
  return Status::Ok();
}

Status ApplyPlanners(const json& j, PlannerConfig& c, const std::string& path) {
  JsonReader r(j, path);
  const json* sub = nullptr;
  LW_RETURN_IF_ERROR(r.Object("random_walker", sub));
  if (sub) {
    JsonReader rw(*sub, r.KeyPath("random_walker"));
    LW_RETURN_IF_ERROR(rw.Bool("shared_seed", c.random_walker_shared_seed));
    LW_RETURN_IF_ERROR(rw.Bool("carry_direction", c.random_walker_carry_direction));
    LW_RETURN_IF_ERROR(rw.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(r.Object("pso", sub));
  if (sub) {
    JsonReader pso(*sub, r.KeyPath("pso"));
    LW_RETURN_IF_ERROR(pso.Enum("velocity", c.pso_velocity, kPsoVelocityNames));
    LW_RETURN_IF_ERROR(pso.Bool("carry_velocity", c.pso_carry_velocity));
    LW_RETURN_IF_ERROR(pso.Number("max_speed", c.pso_max_speed, 1e-3, 100.0));
    LW_RETURN_IF_ERROR(
        ParseCoefficients(pso.Find("exploration"), pso.KeyPath("exploration"), c.pso_exploration));
    LW_RETURN_IF_ERROR(ParseCoefficients(pso.Find("exploitation"), pso.KeyPath("exploitation"),
                                         c.pso_exploitation));
    LW_RETURN_IF_ERROR(pso.Number("switch_distance", c.pso_switch_distance, 0.0, 1e6));
    LW_RETURN_IF_ERROR(pso.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(r.Object("ddqn", sub));
  if (sub) {
    JsonReader ddqn(*sub, r.KeyPath("ddqn"));
    LW_RETURN_IF_ERROR(ddqn.Integer("revisit_steps", c.ddqn_revisit_steps, 0, 50));
    LW_RETURN_IF_ERROR(ddqn.RejectUnknown());
  }
  return r.RejectUnknown();
}

}  // namespace

int EnvironmentConfig::max_steps() const {
  return static_cast<int>(std::floor(fleet.budget / fleet.movement_length)) + 1;
}

Status Validate(const EnvironmentConfig& c) {
  const FleetConfig& f = c.fleet;
  if (f.sensor_sds.empty() || f.sensor_sds.size() > 64)
    return Status::InvalidArgument("fleet.sensor_sds: needs 1 to 64 agents");
  if (!(f.sd_min > 0.0 && f.sd_min < f.sd_max))
    return Status::InvalidArgument("fleet.sd_min: needs 0 < sd_min < sd_max");
  if (!f.random_sds) {
    for (size_t i = 0; i < f.sensor_sds.size(); ++i) {
      const double sd = f.sensor_sds[i];
      if (!std::isfinite(sd) || sd < f.sd_min || sd > f.sd_max) {
        std::ostringstream msg;
        msg << "fleet.sensor_sds[" << i << "]: " << sd << " is outside [" << f.sd_min << ", "
            << f.sd_max << "]";
        return Status::InvalidArgument(msg.str());
      }
    }
  }
  if (f.deployment == Deployment::kAssigned && !f.deployment_cells.empty() &&
      f.deployment_cells.size() < f.sensor_sds.size())
    return Status::InvalidArgument(
        "fleet.deployment_cells: assigned deployment needs one cell per agent");
  const GpConfig& g = c.gp;
  if (!(g.length_scale_min < g.length_scale_max))
    return Status::InvalidArgument("gp.length_scale_min: must be below gp.length_scale_max");
  if (g.length_scale_init <= g.length_scale_min || g.length_scale_init >= g.length_scale_max)
    return Status::InvalidArgument(
        "gp.length_scale_init: must lie strictly inside the length-scale bounds");
  if (!(g.output_scale_min < g.output_scale_max))
    return Status::InvalidArgument("gp.output_scale_min: must be below gp.output_scale_max");
  if (g.fit == HyperparameterFit::kExact &&
      (g.output_scale_init < g.output_scale_min || g.output_scale_init > g.output_scale_max))
    return Status::InvalidArgument("gp.output_scale_init: outside the output-scale bounds");
  if (c.ground_truth.c_min > c.ground_truth.c_max)
    return Status::InvalidArgument("ground_truth.c_range: lo must not exceed hi");
  return Status::Ok();
}

Status ApplyJson(const json& j, EnvironmentConfig& c) {
  if (!j.is_object()) return Status::InvalidArgument("config: expected a JSON object");
  JsonReader r(j, "");
  if (const json* v = r.Find("map")) {
    if (!v->is_string() || v->get<std::string>().empty())
      return Status::InvalidArgument("map: expected a map name");
    c.map = v->get<std::string>();
  }
  if (const json* v = r.Find("seed")) {
    // A non-negative integer, whether it was parsed (unsigned) or built in code (signed).
    if (!v->is_number_integer() || (!v->is_number_unsigned() && v->get<int64_t>() < 0))
      return Status::InvalidArgument("seed: expected a non-negative integer");
    c.seed = v->get<uint64_t>();
  }
  if (const json* v = r.Find("$comment"); v && !v->is_string())
    return Status::InvalidArgument("$comment: expected a string");
  const json* sub = nullptr;
  LW_RETURN_IF_ERROR(r.Object("ground_truth", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyGroundTruth(*sub, c.ground_truth, "ground_truth"));
  LW_RETURN_IF_ERROR(r.Object("fleet", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyFleet(*sub, c.fleet, "fleet"));
  LW_RETURN_IF_ERROR(r.Object("gp", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyGp(*sub, c.gp, "gp"));
  LW_RETURN_IF_ERROR(r.Object("observation", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyObservation(*sub, c.observation, "observation"));
  LW_RETURN_IF_ERROR(r.Object("reward", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyReward(*sub, c.reward, "reward"));
  LW_RETURN_IF_ERROR(r.Object("metrics", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyMetrics(*sub, c.metrics, "metrics"));
  LW_RETURN_IF_ERROR(r.Object("planners", sub));
  if (sub) LW_RETURN_IF_ERROR(ApplyPlanners(*sub, c.planners, "planners"));
  LW_RETURN_IF_ERROR(r.RejectUnknown());
  return Validate(c);
}

Status ApplyJsonFile(const std::string& path, EnvironmentConfig& c) {
  Result<json> read = ReadJsonFile(path, "config");
  if (!read.ok()) return read.status();
  Status st = ApplyJson(read.value(), c);
  if (!st.ok()) return Status::InvalidArgument(path + ": " + st.message());
  return st;
}

json ToJson(const EnvironmentConfig& c) {
  json cells = json::array();
  for (const Cell& cell : c.fleet.deployment_cells) cells.push_back({cell.row, cell.col});
  return {
      {"map", c.map},
      {"seed", c.seed},
      {"ground_truth",
       {{"max_peaks", c.ground_truth.max_peaks},
        {"c_range", {c.ground_truth.c_min, c.ground_truth.c_max}}}},
      {"fleet",
       {{"sensor_sds", c.fleet.random_sds ? json("random") : json(c.fleet.sensor_sds)},
        {"num_agents", c.num_agents()},
        {"sensor_noise", NameOf(c.fleet.sensor_noise, kNoiseNames)},
        {"sd_min", c.fleet.sd_min},
        {"sd_max", c.fleet.sd_max},
        {"sd_draw", NameOf(c.fleet.sd_draw, kSdDrawNames)},
        {"sd_log_uniform_share", c.fleet.sd_log_uniform_share},
        {"movement_length", c.fleet.movement_length},
        {"budget", c.fleet.budget},
        {"influence_radius", c.fleet.influence_radius},
        {"deployment", NameOf(c.fleet.deployment, kDeploymentNames)},
        {"deployment_cells", cells},
        {"collisions_within_fleet", c.fleet.collisions_within_fleet},
        {"max_collisions", c.fleet.max_collisions},
        {"full_action_mask", c.fleet.full_action_mask}}},
      {"gp",
       {{"length_scale_init", c.gp.length_scale_init},
        {"length_scale_min", c.gp.length_scale_min},
        {"length_scale_max", c.gp.length_scale_max},
        {"output_scale_init", c.gp.output_scale_init},
        {"output_scale_min", c.gp.output_scale_min},
        {"output_scale_max", c.gp.output_scale_max},
        {"fit", NameOf(c.gp.fit, kFitNames)},
        {"adam_lr", c.gp.adam_lr},
        {"max_iterations", c.gp.max_iterations},
        {"stop_tolerance", c.gp.stop_tolerance},
        {"uncertainty_scale", c.gp.uncertainty_scale},
        {"variance_floor", c.gp.variance_floor},
        {"precision", NameOf(c.gp.precision, kPrecisionNames)},
        {"sample_rule", NameOf(c.gp.sample_rule, kSampleRuleNames)},
        {"refit_every", c.gp.refit_every},
        {"backend", NameOf(c.gp.backend, kBackendNames)},
        {"inducing_points", c.gp.inducing_points},
        {"fit_samples", c.gp.fit_samples}}},
      {"observation",
       {{"channel", NameOf(c.observation.channel, kChannelNames)},
        {"agent_knowledge", NameOf(c.observation.agent_knowledge, kAgentKnowledgeNames)}}},
      {"reward",
       {{"c1", c.reward.c1},
        {"c2", c.reward.c2},
        {"c2_sd_cutoff", c.reward.c2_sd_cutoff},
        {"c3", c.reward.c3},
        {"error_weight", c.reward.error_weight},
        {"error_peak_weight", c.reward.error_peak_weight},
        {"share_weights", NameOf(c.reward.share_weights, kShareNames)},
        {"knowledge_weight", NameOf(c.reward.knowledge_weight, kKnowledgeWeightNames)},
        {"knowledge_term", c.reward.knowledge_term},
        {"collision_reward", c.reward.collision_reward}}},
      {"metrics",
       {{"peak_error", NameOf(c.metrics.peak_error, kPeakNames)},
        {"peak_threshold", c.metrics.peak_threshold}}},
      {"planners",
       {{"random_walker",
         {{"shared_seed", c.planners.random_walker_shared_seed},
          {"carry_direction", c.planners.random_walker_carry_direction}}},
        {"pso",
         {{"velocity", NameOf(c.planners.pso_velocity, kPsoVelocityNames)},
          {"carry_velocity", c.planners.pso_carry_velocity},
          {"max_speed", c.planners.pso_max_speed},
          {"exploration", c.planners.pso_exploration},
          {"exploitation", c.planners.pso_exploitation},
          {"switch_distance", c.planners.pso_switch_distance}}},
        {"ddqn", {{"revisit_steps", c.planners.ddqn_revisit_steps}}}}},
  };
}

}  // namespace lakewatch
