// Prioritized experience replay (Schaul et al. 2016; docs/implementation-notes.md §9) with compact
// storage. A transition (o, a, r, o', done) keeps only what the observation
// cannot rebuild from the map: the GP mean and the third channel over the water
// cells, quantized to uint16 (floor(x * 65535), as the reference quantizes), plus
// the agents' cells and k values and the observer's SD. The navigation channel
// comes from the map. Memory per transition, for W water cells and N agents:
//   2 observations x (2 W x 2 bytes + N x 8 bytes + 1) + 10 bytes, plus 32 bytes of trees
//   (sum and min over a power-of-two leaf count, at worst twice the capacity);
// Ypacarai (W = 827, N = 4): 6.72 KB, so 1e6 transitions take 6.7 GB (< 8 GB).
//
// Priorities: p_i = delta_i^2 + 1e-6 (reference) or |delta_i| + 1e-6 (the paper's PER);
// stored as p_i^alpha. New transitions get max_p^alpha (max_p starts at 1). Sampling
// is stratified: the total mass is cut into B equal segments, one draw in each.
// IS weights: w_i = (N P(i))^-beta / max_j w_j, the max from the smallest priority.
#pragma once

#include <cstdint>
#include <vector>

#include "core/grid_map.h"
#include "core/observation.h"
#include "core/rng.h"
#include "core/status.h"

namespace lakewatch {

// Sum and min over a power-of-two leaf array, O(log n) update and prefix search.
class SumMinTree {
 public:
  explicit SumMinTree(int capacity);
  void Set(int i, double value);
  double Get(int i) const { return sum_[leaves_ + i]; }
  double Total() const { return sum_[1]; }
  double Min() const { return min_[1]; }
  // The smallest i with prefix sum (leaves 0..i) > mass, for mass in [0, Total()).
  int Find(double mass) const;

 private:
  int leaves_;
  std::vector<double> sum_, min_;
};

// One observation as stored, in one of two forms:
//  - map-fixed networks: the changing channels over water cells, and the fleet;
//  - the map-agnostic network: its foveated view (foveated_view.h) alone, 8 bits a value,
//    which does not depend on the map (so one buffer holds episodes of many lakes).
struct CompactObservation {
  std::vector<uint16_t> mean;      // per water cell, floor(mu * 65535)
  std::vector<uint16_t> channel2;  // knowledge or scaled uncertainty, likewise
  std::vector<Cell> positions;     // observer first, then the other active agents
  std::vector<float> knowledge;    // their k_agent, same order
  std::vector<uint8_t> view;       // the foveated view, round(v * 255); empty for map-fixed
  float sd = 0.0f;                 // the observer's SD
  float budget_left = 1.0f;        // Observation::budget_left (read by clocked networks)
};

// Encodes an observation built by BuildObservation (lossy only in the quantization).
CompactObservation Compress(const GridMap& map, const Observation& o);
// Decodes into `out` (5 x H x W floats at out[0..5HW)).
void Decompress(const GridMap& map, const CompactObservation& c, float* out);
// The foveated form: FoveatedSize(o.channels) values, each round(clip(v, 0, 1) * 255).
CompactObservation CompressFoveated(const Observation& o);
// Decodes c.view.size() values into `out`.
void DecompressFoveated(const CompactObservation& c, float* out);

enum class PriorityForm { kSquaredError, kAbsoluteError };

struct ReplayConfig {
  int capacity = 1000000;
  double alpha = 0.2;
  double epsilon = 1e-6;
  PriorityForm priority = PriorityForm::kSquaredError;
};

struct Transition {
  CompactObservation observation, next_observation;
  int action = 0;
  float reward = 0.0f;
  bool done = false;
};

struct SampledBatch {
  std::vector<int> indices;
  std::vector<double> weights;  // importance-sampling weights, max 1
};

class ReplayBuffer {
 public:
  // Storage is allocated once, flat: `water_cells` and `max_agents` fix the shapes.
  ReplayBuffer(const ReplayConfig& config, int water_cells, int max_agents);
  // For foveated observations: FoveatedSize(observation_channels) bytes per observation,
  // any map.
  static ReplayBuffer ForFoveatedViews(const ReplayConfig& config,
                                       int observation_channels = kObservationChannels);

  // Observations must have `water_cells` values and at most `max_agents` agents.
  void Add(const Transition& t);
  // With an initial priority from a TD error an actor computed (Ape-X), not max_p.
  void Add(const Transition& t, double td_error);
  int size() const { return size_; }
  int capacity() const { return config_.capacity; }
  Transition at(int i) const;

  SampledBatch Sample(int batch, double beta, Rng& rng) const;
  // New priorities from the TD errors of a sampled batch.
  void UpdatePriorities(const std::vector<int>& indices, const std::vector<double>& td_errors);
  double priority(int i) const { return tree_.Get(i); }  // p_i^alpha
  double max_priority() const { return max_priority_; }

  // The whole buffer, priorities included, as one binary blob (for checkpoints).
  std::string Serialize() const;
  Status Deserialize(const std::string& blob);

  // Bytes per transition for these shapes, trees included (see the header comment).
  static double BytesPerTransition(int water_cells, int max_agents);
  // Foveated: 2 x 5 625 bytes of views, 20 of the rest, 32 of trees: 11.3 KB (with the
  // uncertainty plane 2 x 6 750 bytes of views: 13.5 KB).
  static double BytesPerFoveatedTransition(int observation_channels = kObservationChannels);

 private:
  void Grow(int slots);
  void Store(int slot, int which, const CompactObservation& o);
  CompactObservation Load(int slot, int which) const;

  ReplayConfig config_;
  int water_, agents_;
  // Per slot and observation (0 = o, 1 = o'): mean and channel 2 over the water cells,
  // then the fleet: count, cells (int16 row, col) and k values, and the budget left;
  // per slot: SD, action, reward, done.
  std::vector<uint16_t> maps_;
  int view_ = 0;  // bytes per foveated view; 0 for map-fixed observations
  std::vector<uint8_t> views_;
  std::vector<int16_t> cells_;
  std::vector<float> knowledge_;
  std::vector<uint8_t> counts_;
  std::vector<float> sd_, reward_;
  std::vector<float> budget_left_;  // two per slot: o and o'
  std::vector<uint8_t> action_, done_;
  SumMinTree tree_;
  int allocated_ = 0;
  int next_ = 0;
  int size_ = 0;
  double max_priority_ = 1.0;
};

}  // namespace lakewatch
