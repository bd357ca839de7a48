// Fresh networks and their policy files, for the tests of the network variants.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "rl/ddqn_learner.h"

namespace lakewatch::testing {

// A freshly initialised network of `architecture` (seeded by `seed`) for `map`.
inline std::unique_ptr<DdqnLearner> FreshNetwork(const std::string& architecture,
                                                 const GridMap& map, uint64_t seed = 0) {
  LearnerConfig config;
  config.network.architecture = architecture;
  config.seed = seed;
  Result<std::unique_ptr<DdqnLearner>> learner = DdqnLearner::Create(config, map);
  EXPECT_TRUE(learner.ok()) << learner.message();
  return learner.take();
}

// A policy file path in the temporary folder, unique to this process and `name`.
inline std::string TempPolicyPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lakewatch_" + name + "_" + std::to_string(::getpid()) + ".pt"))
      .string();
}

// Saves `network` as a policy (weights only) at `path` and returns the file's first line.
inline std::string SavedHeaderLine(const DdqnLearner& network, const std::string& path) {
  EXPECT_TRUE(network.Save(path, /*training_state=*/false).ok());
  std::string first_line;
  std::getline(std::ifstream(path), first_line);
  return first_line;
}

}  // namespace lakewatch::testing
