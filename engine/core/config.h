// Environment configuration: one struct per concern, every field with its
// meaning, unit and paper symbol. Defaults are the reference implementation's
// values in cells (docs/implementation-notes.md §1-§7; paper Table 1), so a default-constructed
// EnvironmentConfig is the reference's training environment except where a
// comment says otherwise. JSON is parsed in one place (config.cc): unknown
// keys and out-of-range values are rejected with the key's path.
#pragma once

#include <string>
#include <vector>

#include "core/cell.h"
#include "core/status.h"

namespace lakewatch {

struct GroundTruthConfig {
  // Peaks per episode are drawn uniformly from {1, ..., max_peaks} (paper Table 1: [1, 4]).
  int max_peaks = 4;
  // Shekel c_i ~ U[c_min, c_max). "reference" = [5, 15] (what the code evaluates:
  // docs/implementation-notes.md §2); "paper" = [0.5, 1.5] (Table 1). A JSON array [lo, hi] sets it
  // directly.
  double c_min = 5.0;
  double c_max = 15.0;
};

enum class Deployment {
  kFixed,     // random permutation of the deployment cells each episode (paper §III-A)
  kAssigned,  // agent i always starts at deployment cell i
  kArea,      // distinct water cells of the 5x5 block centred on the deployment cells
  kRandom,    // distinct random water cells anywhere
};

// How random SDs are drawn per episode (training), between sd_min and sd_max.
enum class SdDraw {
  kUniform,     // SD ~ U[sd_min, sd_max): the reference (docs/implementation-notes.md §3)
  kLogUniform,  // ln SD ~ U[ln sd_min, ln sd_max): as many precise sensors as poor ones per decade
  // Per episode, a coin (fleet.sd_log_uniform_share) picks one of the two for the whole fleet.
  // Under the uniform draw a fleet of four whose SDs are all below 0.1 (the paper's combination
  // 1) comes once in about 700 episodes; under a fair coin once in about 11, while fleets of
  // poor sensors stay common.
  kUniformOrLogUniform,
};

enum class SensorNoise {
  kGaussian,  // e ~ N(0, SD), the reference
  kUniform,   // e ~ U(-sqrt(3) SD, sqrt(3) SD): the paper's "uniform", with the same SD
};

struct FleetConfig {
  // Sensor SD per agent (sigma_n), dimensionless on the normalized WQP. The number of
  // agents is the length. Default: the paper's combination 1.
  std::vector<double> sensor_sds = {0.007, 0.020, 0.056, 0.091};
  // When true, SDs are drawn per episode from U[sd_min, sd_max) (training:
  // docs/implementation-notes.md §3) and sensor_sds only gives the number of agents.
  bool random_sds = false;
  SensorNoise sensor_noise = SensorNoise::kGaussian;
  double sd_min = 0.005;  // paper Table 1 SD range
  double sd_max = 0.5;
  SdDraw sd_draw = SdDraw::kUniform;  // with random_sds
  // uniform_or_log_uniform: the chance that an episode's fleet is drawn log-uniformly.
  double sd_log_uniform_share = 0.5;
  int movement_length = 2;   // cells per move (500 m at 250 m/cell; d_straight)
  double budget = 100.0;     // d_max in cells (25 km); done when distance > budget
  int influence_radius = 6;  // R_influence in cells; disc (i-r)^2+(j-c)^2 <= R^2
  Deployment deployment = Deployment::kFixed;
  // Overrides the map's deployment cells when non-empty.
  std::vector<Cell> deployment_cells;
  // Agents whose destinations coincide also collide (training: true; heuristic eval: false).
  bool collisions_within_fleet = true;
  // The whole fleet is done when total collisions exceed this (training 10, heuristic eval 1000).
  int max_collisions = 10;
  // Planners pass their actions through consensus AMask (docs/implementation-notes.md §7) when
  // true; when false each planner masks as the reference does (random walker and lawn mower: none;
  // PSO: consensus).
  bool full_action_mask = false;
};

enum class HyperparameterFit {
  kReference,  // Adam lr 0.1 on the reference's parameterization, its stopping rule
               // (docs/implementation-notes.md §4)
  kExact,      // projected BFGS on (log l, log s) within the bounds, run to convergence
  kFixed,      // hyperparameters stay at their initial values
};

enum class Precision { kFloat32, kFloat64 };

// What a cell's new reading does to the sample it has (gp_surrogate.h, docs/implementation-notes.md
// §4):
enum class SampleRule {
  kLowestVariance,  // the reference's: replaced only by a strictly lower variance
  kPrecision,       // fused with it by precision: the posterior of keeping every reading
};

// Beyond this many water cells a map is a field crew's fine grid (GpConfig::refit_every).
inline constexpr int kFineGridWaterCells = 4000;

// Which GP computes the posterior (gp_model.h).
enum class GpBackend {
  kAuto,    // exact while its buffers fit kExactGpMemoryBytes, sparse beyond (Scenario::Create)
  kExact,   // every sample (gp_surrogate.h)
  kSparse,  // inducing points on a lattice over the lake (sparse_gp.h)
};
// The most memory gp.backend "auto" gives the exact GP's buffers.
inline constexpr double kExactGpMemoryBytes = 1024.0 * 1024.0 * 1024.0;

struct GpConfig {
  double length_scale_init = 5.0;  // l at each episode reset, cells (paper: 1325 m)
  double length_scale_min = 0.1;   // l bounds, cells (reference sigmoid range)
  double length_scale_max = 20.0;
  double output_scale_init = 0.69314718055994531;  // s = softplus(0) = ln 2
  double output_scale_min = 1e-4;                  // bounds used by the exact fit only
  double output_scale_max = 10.0;
  HyperparameterFit fit = HyperparameterFit::kReference;
  double adam_lr = 0.1;
  int max_iterations = 50;  // Adam iterations per fit (reference) / BFGS iterations (exact)
  double stop_tolerance =
      0.01;  // stop when |L_it - L_first| < tol (reference quirk, docs/implementation-notes.md §4)
  double uncertainty_scale =
      0.19;  // uncertainty map = clip(std / 0.19, 0, 1) (docs/implementation-notes.md §4)
  double variance_floor = 1e-6;  // posterior variance clamp (GPyTorch)
  // Arithmetic of the two O(n^3) parts of a step: the posterior-variance solve and the
  // reference fit's (K + D)^-1. float32 is the reference's precision (GPyTorch runs in
  // float32) and about twice as fast; the mean, the Cholesky factor, the likelihood and
  // the exact fit are float64 always. Measured gap on a 51-step episode: std 3e-6,
  // gradient 3e-7 relative (tests/engine/core/gp_surrogate_test.cc).
  Precision precision = Precision::kFloat32;
  SampleRule sample_rule = SampleRule::kLowestVariance;
  // Hyperparameters fitted every k-th step (1: every step, as the reference); in between
  // they stand, and the posterior is updated by the new samples alone (O(n m) a sample).
  // 0: chosen by the map (Scenario::Create): every step up to kFineGridWaterCells water
  // cells (the paper's lakes), every 10th beyond, where a refit costs ~20x the step
  // (docs/performance.md).
  int refit_every = 0;
  GpBackend backend = GpBackend::kAuto;
  // The sparse backend: at most this many inducing points on a square lattice over the
  // lake (its spacing the smallest that keeps within it), and at most this many samples,
  // spread over the mission, seen by the hyperparameter fit.
  int inducing_points = 400;
  int fit_samples = 1000;
};

enum class KnowledgeChannel { kKnowledge, kUncertainty };  // O_K or O_sigma (paper Eq. 9)
enum class AgentKnowledge {
  kLinear,
  kInverse
};  // k_agent(SD), docs/implementation-notes.md §3 vs paper

struct ObservationConfig {
  KnowledgeChannel channel = KnowledgeChannel::kKnowledge;
  // "linear": k = 1 - 0.75 (SD - sd_min)/(sd_max - sd_min) (reference);
  // "inverse": k = 0.25 + 0.75 (1/SD - 1/sd_max)/(1/sd_min - 1/sd_max) (paper's prose).
  AgentKnowledge agent_knowledge = AgentKnowledge::kLinear;
};

enum class ShareWeights {
  kInverseSd,  // w_n = (1/SD_n) / sum_j (1/SD_j) over covering agents (reference HEAD)
  kPaperEq10,  // w_n = 1 - SD_n / sum_j SD_j (paper Eq. 10)
  kCount,      // w_n = 1 / count of covering agents (paper-era code, 29777cf)
};
enum class KnowledgeWeight {
  kReference,  // better agent (k_local != 0, k_local < k_agent): clip(0.25 + k_agent - k_local)
  kPaperEq13,  // Eq. 13 as printed: 0.25 + k_agent - k_local when k_agent < k_local
};

struct RewardConfig {
  double c1 = 10.0;   // C1, weight of r_mu (Eq. 11)
  double c2 = 0.0;    // C2, weight of r_sigma (Eq. 12)
  double c3 = 100.0;  // C3, weight of r_km (Eq. 14)
  // Not in the paper: above 0, C2 pays only precise sensors for covering the lake, each agent's
  // C2 scaled by max(0, 1 - SD_n / c2_sd_cutoff) (reward.h); 0 pays every sensor alike.
  double c2_sd_cutoff = 0.0;
  // Not in the paper: the weight of r_err, the fall of the map's squared error against the
  // ground truth (reward.h). Training only: a planner never sees the truth it is scored on.
  double error_weight = 0.0;
  double error_peak_weight = 20.0;  // a peak cell's (y >= peak threshold) extra weight, times y
  ShareWeights share_weights = ShareWeights::kInverseSd;
  KnowledgeWeight knowledge_weight = KnowledgeWeight::kReference;
  // The knowledge-and-measure term (switch ponderation_by_measure_importance).
  bool knowledge_term = true;
  double collision_reward = -1.0;
};

enum class PeakError {
  kWeighted,  // over Y >= 0.9, weighted by Y (reference)
  kPaper,     // over Y > 0.9, unweighted (paper §V-A)
};

struct MetricsConfig {
  PeakError peak_error = PeakError::kWeighted;
  double peak_threshold = 0.9;
};

enum class PsoVelocity {
  kPaper,  // each component clipped to [-max_speed, max_speed] (paper era, 9dbc0b7)
  kHead,   // |v| rescaled to max_speed when above it (the 2026 refactor)
};

// Options of the heuristic planners (docs/implementation-notes.md §10).
struct PlannerConfig {
  // Paper era: all agents' random-walker generators start from one seed (same draws);
  // HEAD: agent i has its own.
  bool random_walker_shared_seed = false;
  // The reference keeps the walker's direction, and the paper-era PSO its velocity, from
  // one episode to the next. Off, every episode starts afresh; on, a planner's episodes
  // of one fleet run in order on one thread (results still do not depend on threads).
  bool random_walker_carry_direction = false;
  bool pso_carry_velocity = false;
  PsoVelocity pso_velocity = PsoVelocity::kPaper;
  double pso_max_speed = 2.0;  // cells per step
  // Acceleration coefficients (c1 pbest, c2 gbest, c3 max uncertainty, c4 max mean) from
  // AquaFeL-PSO: exploration while the distance travelled is <= pso_switch_distance.
  std::vector<double> pso_exploration = {2.0187, 0.0, 3.2697, 0.0};
  std::vector<double> pso_exploitation = {3.6845, 1.5614, 0.0, 3.6703};
  double pso_switch_distance = 50.0;  // cells
  // ddqn: a move back onto a cell the vehicle stood on in its last `ddqn_revisit_steps`
  // steps scores kRevisitQ (a last resort, above the reverse move's kNoGoBackQ), so that a
  // vehicle cannot circle a small loop for the rest of its budget (no-go-back forbids
  // only turning back). 0: off, the paper's masks alone.
  int ddqn_revisit_steps = 3;
};

struct EnvironmentConfig {
  std::string map = "ypacarai";  // built-in map name (see maps/)
  uint64_t seed = 3;             // the one seed (evaluation seed of the paper)
  GroundTruthConfig ground_truth;
  FleetConfig fleet;
  GpConfig gp;
  ObservationConfig observation;
  RewardConfig reward;
  MetricsConfig metrics;
  PlannerConfig planners;

  int num_agents() const { return static_cast<int>(fleet.sensor_sds.size()); }
  // At most floor(budget / movement) + 1 moves per agent (51 for the defaults).
  int max_steps() const;
};

// Checks every range and cross-field rule; the message names the key.
Status Validate(const EnvironmentConfig& config);

}  // namespace lakewatch
