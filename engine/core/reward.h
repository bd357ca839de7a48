// The reward of each agent for one fleet step (paper §IV-D, Eqs. 10-15;
// docs/implementation-notes.md §6).
//
//   dmu = |mu - mu'|, du = |u - u'|   (clipped mean and scaled uncertainty, after vs before)
//   r_mu(n)    = sum_{x in I_n} dmu(x) w_n(x)                                  (Eq. 11)
//   r_sigma(n) = sum_{x in I_n} du(x)  w_n(x)                                  (Eq. 12)
//   w_n(x)     = (1/SD_n) / sum_{j covers x} (1/SD_j)     inverse_sd (reference default)
//              = 1 - SD_n / sum_{j covers x} SD_j         paper_eq10 (Eq. 10)
//              = 1 / #{j covers x}                        count (paper-era code)
//   k_local    = K(x_n) if nonzero, else the mean of the 3 largest values of K's 3x3 window
//   w_know     = clip(0.25 + k_agent - k_local, 0, 1)  if k_local != 0 and k_local < k_agent
//              = 1 - k_local                           otherwise            (reference)
//     paper_eq13: 0.25 + k_agent - k_local if k_agent < k_local, else 1 - k_local  (Eq. 13)
//   r_km(n)    = w_know * w_meas, w_meas = this step's reading at x_n          (Eq. 14)
//   R(n)       = (C1 r_mu + C2 r_sigma + C3 r_km) / cost(a_n)                  (Eq. 15)
// Not in the paper (c2_sd_cutoff > 0): C2 becomes C2 max(0, 1 - SD_n / c2_sd_cutoff) per agent,
// so that a precise sensor is paid for covering unseen water and a poor one, whose readings
// map little of what it covers, only for R2's terms; the network reads its SD and can tell.
// cost = 1 straight, sqrt(2) diagonal; a collision replaces R by collision_reward (-1);
// agents not acting this step get 0. I_n is the disc of radius R_influence at the new cell.
//
// Not in the paper, for training in simulation only (error_weight > 0): what the map's
// error fell by where the agent's readings act, peaks weighted by y as the default
// (weighted) peak metric weighs them,
//   r_err(n) = sum_{x in I_n} w_n(x) g(x) ((mu'(x) - y(x))^2 - (mu(x) - y(x))^2)
//   g(x)     = 1 + error_peak_weight * y(x) [y(x) >= peak_threshold]
// added to the base as error_weight * r_err. r_mu rewards any change of the mean, noise
// included; r_err only the changes that bring it nearer the truth y, the RMSE_100 and
// weighted peak RMSE_100 a planner is judged by.
#pragma once

#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/knowledge_map.h"

namespace lakewatch {

struct RewardInputs {
  const GridMap* map = nullptr;
  int influence_radius = 6;
  // Per agent.
  std::vector<Cell> positions;  // after the move
  std::vector<double> sds;
  std::vector<double> knowledge_values;  // k_agent
  std::vector<bool> acting;              // active at the start of the step
  std::vector<bool> collided;
  std::vector<int> actions;
  std::vector<double> readings;  // this step's clipped readings
  // Full-grid maps, before and after this step's fit.
  const std::vector<double>* mean_before = nullptr;
  const std::vector<double>* mean_after = nullptr;
  const std::vector<double>* uncertainty_before = nullptr;
  const std::vector<double>* uncertainty_after = nullptr;
  const KnowledgeMap* knowledge = nullptr;  // updated at the start of the step
  // The ground truth, for r_err only (may be null when error_weight is 0).
  const std::vector<double>* truth = nullptr;
  double peak_threshold = 0.9;
};

// The parts of one agent's reward, for tests and logs.
struct RewardTerms {
  double r_mu = 0.0;
  double r_sigma = 0.0;
  double k_local = 0.0;
  double w_know = 0.0;
  double r_km = 0.0;
  double r_err = 0.0;
  double reward = 0.0;
};

// w_know for one agent (Eq. 13 as the reference computes it, or as printed).
double KnowledgeWeightValue(double k_agent, double k_local, KnowledgeWeight mode);

// Share weight of agent n at a cell given the covering agents' SDs (Eq. 10 and variants).
double ShareWeight(double sd_n, const std::vector<double>& covering_sds, ShareWeights mode);

// Rewards of all agents; `terms`, when given, receives the parts.
std::vector<double> ComputeRewards(const RewardInputs& in, const RewardConfig& config,
                                   std::vector<RewardTerms>* terms = nullptr);

// The cells of a disc of radius r around `center`, clipped to the grid.
std::vector<Cell> InfluenceDisc(const GridMap& map, const Cell& center, int radius);

}  // namespace lakewatch
