// Deterministic random numbers. One seed drives everything, through one
// stream per concern: a stream is derived from (seed, episode, concern), so an
// episode's ground truth, deployment, SDs and noise do not depend on what any
// planner draws, nor on the order in which episodes run on threads.
//
// Generator: xoshiro256** seeded through splitmix64. Distributions are written
// here (not <random>'s) so results are the same with any standard library.
#pragma once

#include <cstdint>
#include <vector>

namespace lakewatch {

enum class Stream : uint64_t {
  kGroundTruth = 1,
  kDeployment = 2,
  kSensorSds = 3,
  kSensorNoise = 4,
  kPlanner = 5,  // planners derive per-agent sub-streams from this one
  kExploration = 6,
  kLake = 7,      // generated lakes (lake_generator.h)
  kGridView = 8,  // the view of the grid a training episode is played through
};

class Rng {
 public:
  explicit Rng(uint64_t seed);
  // The stream for `concern` in episode `episode` of a run seeded with `seed`.
  static Rng ForStream(uint64_t seed, uint64_t episode, Stream concern, uint64_t sub = 0);

  uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), unbiased (rejection). n > 0.
  uint64_t UniformInt(uint64_t n);
  // Standard normal N(0, 1), Marsaglia's polar method.
  double Normal();
  // A uniformly random permutation of 0..n-1 (Fisher-Yates).
  std::vector<int> Permutation(int n);

  // The whole state, for checkpoints: restoring it continues the same sequence.
  std::vector<uint64_t> State() const;
  void Restore(const std::vector<uint64_t>& state);

 private:
  uint64_t s_[4];
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace lakewatch
