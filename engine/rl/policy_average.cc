#include "rl/policy_average.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "core/grid_map.h"
#include "rl/ddqn_learner.h"
#include "rl/policy_library.h"

namespace lakewatch {

Result<AveragedPolicy> AveragePolicies(const std::vector<std::string>& inputs,
                                       const std::string& output) {
  if (inputs.size() < 2)
    return Status::InvalidArgument("average: give at least two policy files (got " +
                                   std::to_string(inputs.size()) + ")");
  Result<PolicyHeader> first = ReadPolicyHeader(inputs[0]);
  if (!first.ok()) return first.status();
  Result<TrainedSettings> first_trained = ReadTrainedSettings(inputs[0]);
  if (!first_trained.ok()) return first_trained.status();
  // Loading needs a map of the size a map-fixed network takes; any map for a foveated one.
  const int rows = first.value().map_agnostic ? 58 : first.value().rows;
  const int cols = first.value().map_agnostic ? 38 : first.value().cols;
  const GridMap map("average", rows, cols,
                    std::vector<uint8_t>(static_cast<size_t>(rows) * cols, 1));

  std::vector<std::vector<float>> weights;
  std::unique_ptr<DdqnLearner> holder;
  for (const std::string& path : inputs) {
    Result<PolicyHeader> header = ReadPolicyHeader(path);
    if (!header.ok()) return header.status();
    if (header.value().architecture != first.value().architecture ||
        header.value().rows != first.value().rows || header.value().cols != first.value().cols)
      return Status::InvalidArgument(path + ": its network (" + header.value().input + ") is not " +
                                     inputs[0] + "'s (" + first.value().input +
                                     "); only networks of one architecture can be averaged");
    Result<TrainedSettings> trained = ReadTrainedSettings(path);
    if (!trained.ok()) return trained.status();
    if (trained.value().channel != first_trained.value().channel)
      return Status::InvalidArgument(
          path + ": it was trained on another observation channel than " + inputs[0] +
          " (their config.json files differ in "
          "environment.observation.channel)");
    if (trained.value().grid_views != first_trained.value().grid_views)
      return Status::InvalidArgument(path + ": it was trained through " +
                                     std::to_string(trained.value().grid_views) +
                                     " views of the grid, " + inputs[0] + " through " +
                                     std::to_string(first_trained.value().grid_views) +
                                     " (their config.json files differ in grid_views)");
    Result<std::unique_ptr<DdqnLearner>> learner = DdqnLearner::FromPolicyFile(path, map);
    if (!learner.ok()) return learner.status();
    weights.push_back(learner.value()->FlatParameters());
    if (!holder) holder = learner.take();
  }

  const size_t n = weights[0].size();
  std::vector<double> sum(n, 0.0);
  for (const std::vector<float>& w : weights)
    for (size_t i = 0; i < n; ++i) sum[i] += w[i];
  std::vector<float> mean(n);
  const double k = static_cast<double>(weights.size());
  for (size_t i = 0; i < n; ++i) mean[i] = static_cast<float>(sum[i] / k);

  AveragedPolicy result;
  result.networks = static_cast<int>(weights.size());
  result.parameters = static_cast<int64_t>(n);
  for (const std::vector<float>& w : weights) {
    double distance = 0.0;
    for (size_t i = 0; i < n; ++i) distance += std::fabs(static_cast<double>(w[i]) - mean[i]);
    result.largest_mean_distance = std::max(result.largest_mean_distance, distance / n);
  }
  holder->SetFlatParameters(mean);
  Status saved = holder->Save(output, /*training_state=*/false);
  if (!saved.ok()) return saved;
  return result;
}

}  // namespace lakewatch
