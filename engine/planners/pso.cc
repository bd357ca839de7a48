#include "planners/pso.h"

#include <algorithm>
#include <cmath>

namespace lakewatch {

namespace {
// First row-major index of the maximum over the whole grid.
Cell ArgMaxCell(const GridMap& map, const std::vector<double>& values) {
  int best = 0;
  for (int i = 1; i < map.size(); ++i)
    if (values[i] > values[best]) best = i;
  return map.cell(best);
}
}  // namespace

QValues Pso::Scores(double v_row, double v_col) {
  const double norm = std::sqrt(v_row * v_row + v_col * v_col);
  const double d_row = v_row / norm, d_col = v_col / norm;  // NaN when v = 0, as numpy
  QValues q;
  for (int a = 0; a < kActionCount; ++a) {
    const double angle = 2.0 * M_PI * a / kActionCount;
    const double dr = std::cos(angle) - d_row, dc = std::sin(angle) - d_col;
    q[a] = 1.0 / std::sqrt(dr * dr + dc * dc);
  }
  return q;
}

void Pso::Reset(const Episode& episode) {
  std::vector<Particle> fresh(episode.agents().size());
  if (config_.pso_carry_velocity && particles_.size() == fresh.size())
    for (size_t i = 0; i < fresh.size(); ++i)
      fresh[i].v[0] = particles_[i].v[0], fresh[i].v[1] = particles_[i].v[1];
  particles_ = std::move(fresh);
  gbest_value_ = -1.0;
  rng_ = Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kPlanner);
}

void Pso::AgentJoined(const Episode& episode) { particles_.resize(episode.agents().size()); }

std::vector<int> Pso::Act(const Episode& episode) {
  const std::vector<AgentState>& fleet = episode.agents();
  const GridMap& map = episode.map();
  const int n = static_cast<int>(fleet.size());
  // Bests from this step's readings (readings in [0, 1], so -1 means none yet).
  for (int i = 0; i < n; ++i) {
    if (!fleet[i].acted_last) continue;
    if (fleet[i].last_reading >= particles_[i].pbest_value) {
      particles_[i].pbest_value = fleet[i].last_reading;
      particles_[i].pbest = fleet[i].position;
    }
    if (fleet[i].last_reading >= gbest_value_) {
      gbest_value_ = fleet[i].last_reading;
      gbest_ = fleet[i].position;
    }
  }
  const Cell max_mu = ArgMaxCell(map, episode.mean_map());
  const Cell max_sigma = ArgMaxCell(map, episode.uncertainty_map());

  std::vector<QValues> q(n);
  for (int i = 0; i < n; ++i) {
    if (!fleet[i].active) continue;
    Particle& p = particles_[i];
    const std::vector<double>& c = fleet[i].distance <= config_.pso_switch_distance
                                       ? config_.pso_exploration
                                       : config_.pso_exploitation;
    const Cell x = fleet[i].position;
    const Cell targets[4] = {p.pbest, gbest_, max_sigma, max_mu};
    double acc[2] = {0.0, 0.0};
    for (int k = 0; k < 4; ++k) {
      const double u = rng_.Uniform();
      acc[0] += c[k] * u * (targets[k].row - x.row);
      acc[1] += c[k] * u * (targets[k].col - x.col);
    }
    p.v[0] += acc[0];
    p.v[1] += acc[1];
    const double vmax = config_.pso_max_speed;
    if (config_.pso_velocity == PsoVelocity::kPaper) {
      p.v[0] = std::clamp(p.v[0], -vmax, vmax);
      p.v[1] = std::clamp(p.v[1], -vmax, vmax);
    } else {
      const double norm = std::hypot(p.v[0], p.v[1]);
      if (norm > vmax) p.v[0] *= vmax / norm, p.v[1] *= vmax / norm;
    }
    q[i] = Scores(p.v[0], p.v[1]);
  }
  return MaskedActions(episode, std::move(q), episode.config().fleet.full_action_mask);
}

}  // namespace lakewatch
