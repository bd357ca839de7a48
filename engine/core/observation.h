// The observation o_n = O(s) of one active agent (paper §IV-C, Eq. 9; docs/implementation-notes.md
// §5): a 5 x H x W tensor plus the observer's raw SD for the dense layer, and (beyond the paper)
// the share of its distance budget left, for networks that read the clock.
//   ch0  navigation map M: 1 water, 0 land
//   ch1  GP mean mu, clipped to [0, 1]
//   ch2  O_K: knowledge map K     |  O_sigma: uncertainty clip(std / 0.19, 0, 1)
//   ch3  P(n): 0 except the observer's cell, which holds its k_agent
//   ch4  P(n-): 0 except the other active agents' cells, each with its own k_agent;
//        the observer's own cell is 0
//   ch5  (beyond the paper, for networks that read it) the GP's uncertainty
//        clip(std / 0.19, 0, 1) beside the knowledge map: where the fleet has not yet
//        sampled, which the reward's R_sigma term (Eq. 12) pays for and O_K alone does not show
#pragma once

#include <vector>

#include "core/cell.h"
#include "core/grid_map.h"

namespace lakewatch {

inline constexpr int kObservationChannels = 5;  // the paper's
inline constexpr int kUncertaintyPlane = 5;     // the sixth channel, when observed
inline constexpr int kObservationChannelsWithUncertainty = 6;

struct Observation {
  int rows = 0;
  int cols = 0;
  int channels = kObservationChannels;  // 5, or 6 with the uncertainty plane
  std::vector<float> data;              // channel-major: data[(ch * rows + r) * cols + c]
  double sd = 0.0;                      // the observer's raw sensor SD (not normalized)
  Cell observer;                        // the observer's cell
  // b = clip(1 - distance / d_max, 0, 1): an agent is done when its budget is spent, so
  // without b the value of a state is ambiguous in time (Pardo et al., "Time Limits in
  // Reinforcement Learning", 2018). Set by Episode::Observe.
  double budget_left = 1.0;

  float at(int channel, int row, int col) const {
    return data[(static_cast<size_t>(channel) * rows + row) * cols + col];
  }
};

// What the observation needs of the fleet: every agent's cell, k_agent and whether active.
struct FleetView {
  std::vector<Cell> positions;
  std::vector<double> knowledge_values;  // k_agent per agent
  std::vector<double> sds;
  std::vector<bool> active;
};

// Fills `out` for `observer`. `mean` and `channel2` are full-grid maps (land 0); with
// `uncertainty` (the scaled std map), `out` also gets channel 5.
void BuildObservation(const GridMap& map, const std::vector<double>& mean,
                      const std::vector<double>& channel2, const FleetView& fleet, int observer,
                      Observation& out, const std::vector<double>* uncertainty = nullptr);

}  // namespace lakewatch
