// Sensors: readings and the agent's knowledge value k_agent (docs/implementation-notes.md §3; paper
// §IV-C).
#pragma once

#include <vector>

#include "core/config.h"
#include "core/rng.h"

namespace lakewatch {

// A reading at a cell with true value Y: clip(Y + e, 0, 1) (paper Eq. 2), e ~ N(0, SD)
// as the reference draws it, or U(-sqrt(3) SD, sqrt(3) SD) -- the same SD -- for the
// paper's "uniform".
double SensorReading(double truth, double sd, Rng& noise,
                     SensorNoise kind = SensorNoise::kGaussian);

// The SDs of a fleet of n agents drawn for one episode (fleet.sd_draw):
//   uniform:      SD = sd_min + (sd_max - sd_min) u
//   log_uniform:  SD = sd_min (sd_max / sd_min)^u
//   uniform_or_log_uniform: a first draw u0 picks log_uniform when u0 < sd_log_uniform_share,
//                           else uniform
// with u ~ U[0, 1) drawn once per agent, in agent order.
std::vector<double> DrawSensorSds(int n, const FleetConfig& fleet, Rng& rng);

// k_agent in [0.25, 1]: the best sensor (sd_min) gives 1, the worst (sd_max) 0.25.
//   linear (reference):  k = 1 - 0.75 (SD - sd_min) / (sd_max - sd_min)
//   inverse (paper):     k = 0.25 + 0.75 (1/SD - 1/sd_max) / (1/sd_min - 1/sd_max)
double AgentKnowledgeValue(double sd, const FleetConfig& fleet, AgentKnowledge mode);

}  // namespace lakewatch
