// Stochastic weight averaging (Izmailov et al. 2018, "Averaging weights leads to wider
// optima and better generalization"): one network whose every weight is the mean of the
// same weight in K networks,
//   theta_avg = (1/K) sum_k theta_k.
// It is meaningful only for networks that lie in one basin of the loss, e.g. snapshots of
// one run at a low learning rate (or a run and the network it was warm-started from); for
// networks trained apart it gives noise. The network has no batch norm, so nothing else
// needs recomputing.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace lakewatch {

struct AveragedPolicy {
  int networks = 0;
  int64_t parameters = 0;  // per network
  // The largest mean absolute difference of one input's weights from the average: a
  // measure of how far apart the networks were (0 for copies of one network).
  double largest_mean_distance = 0.0;
};

// Averages the policy files `inputs` (at least two, the same architecture, map size and
// observation channel) and writes the network-only policy to `output` atomically. Every
// refusal names the file and what did not match.
Result<AveragedPolicy> AveragePolicies(const std::vector<std::string>& inputs,
                                       const std::string& output);

}  // namespace lakewatch
