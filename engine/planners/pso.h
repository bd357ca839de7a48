// GP-based particle swarm optimization (paper §V-D, after AquaFeL-PSO; docs/implementation-notes.md
// §10). Each agent is a particle at x with velocity v:
//   acc = c1 u1 (pbest - x) + c2 u2 (gbest - x) + c3 u3 (x_sigma - x) + c4 u4 (x_mu - x)
//   v  <- v + acc                      (no inertia weight)
//   paper era: each component of v clipped to [-2, 2];  HEAD: |v| rescaled to 2 when above
// pbest: the agent's best reading's cell (ties update); gbest: the fleet's; x_sigma and
// x_mu: the argmax cells of the uncertainty and mean maps (first in row-major order, so
// saturated uncertainty pulls north). u ~ U(0, 1). Coefficients switch from exploration
// to exploitation once the agent has travelled more than 50 cells.
// Action scores: q_a = 1 / |dir_a - v/|v||, dir_a = (cos(2 pi a/8), sin(2 pi a/8)) in
// (row, col); exact alignment is +inf and v = 0 is NaN everywhere (the first unmasked
// action then wins). The scores go through consensus AMask (no no-go-back).
//
// v starts at 0 every episode unless config.planners.pso_carry_velocity keeps it from the
// previous episode, as the paper-era code does.
#pragma once

#include <array>

#include "core/action_mask.h"
#include "core/rng.h"
#include "planners/planner.h"

namespace lakewatch {

class Pso : public Planner {
 public:
  explicit Pso(const PlannerConfig& config) : config_(config) {}
  std::string name() const override { return "pso"; }
  void Reset(const Episode& episode) override;
  void AgentJoined(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<Pso>(*this); }
  bool CarriesStateAcrossEpisodes() const override { return config_.pso_carry_velocity; }

  struct Particle {
    double v[2] = {0.0, 0.0};  // (row, col) cells per step
    Cell pbest;
    double pbest_value = -1.0;
  };
  const std::vector<Particle>& particles() const { return particles_; }

  // The score vector of a velocity (exposed for tests).
  static QValues Scores(double v_row, double v_col);

 private:
  PlannerConfig config_;
  std::vector<Particle> particles_;
  Cell gbest_;
  double gbest_value_ = -1.0;
  Rng rng_{0};
};

}  // namespace lakewatch
