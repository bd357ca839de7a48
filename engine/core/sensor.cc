#include "core/sensor.h"

#include <algorithm>
#include <cmath>

namespace lakewatch {

double SensorReading(double truth, double sd, Rng& noise, SensorNoise kind) {
  const double e = kind == SensorNoise::kGaussian
                       ? sd * noise.Normal()
                       : sd * std::sqrt(3.0) * (2.0 * noise.Uniform() - 1.0);
  return std::clamp(truth + e, 0.0, 1.0);
}

std::vector<double> DrawSensorSds(int n, const FleetConfig& fleet, Rng& rng) {
  bool log_uniform = fleet.sd_draw == SdDraw::kLogUniform;
  if (fleet.sd_draw == SdDraw::kUniformOrLogUniform)
    log_uniform = rng.Uniform() < fleet.sd_log_uniform_share;
  const double log_ratio = std::log(fleet.sd_max / fleet.sd_min);
  std::vector<double> sds(n);
  for (double& sd : sds)
    sd = log_uniform ? fleet.sd_min * std::exp(log_ratio * rng.Uniform())
                     : rng.Uniform(fleet.sd_min, fleet.sd_max);
  return sds;
}

double AgentKnowledgeValue(double sd, const FleetConfig& fleet, AgentKnowledge mode) {
  if (mode == AgentKnowledge::kLinear)
    return 1.0 - 0.75 * (sd - fleet.sd_min) / (fleet.sd_max - fleet.sd_min);
  const double inv = 1.0 / sd, inv_lo = 1.0 / fleet.sd_max, inv_hi = 1.0 / fleet.sd_min;
  return 0.25 + 0.75 * (inv - inv_lo) / (inv_hi - inv_lo);
}

}  // namespace lakewatch
