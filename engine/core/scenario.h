// Scenario: what stays constant over a run of episodes (the MuJoCo "model"):
// the map, the validated configuration and what follows from them.
// Episodes (episode.h) hold everything that changes.
#pragma once

#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

class Scenario {
 public:
  // Validates the configuration against the map (deployment cells, agent count).
  static Result<Scenario> Create(EnvironmentConfig config, GridMap map);

  const EnvironmentConfig& config() const { return config_; }
  const GridMap& map() const { return map_; }
  int num_agents() const { return config_.num_agents(); }
  // The deployment cells in use: the config's override, else the map's.
  const std::vector<Cell>& deployment_cells() const { return deployment_cells_; }
  // Water cells eligible for the "area" deployment.
  const std::vector<Cell>& deployment_area() const { return deployment_area_; }
  // The most GP samples an episode can hold: agents x (max steps + 1), capped by water.
  int sample_capacity() const { return SampleCapacity(num_agents()); }
  int SampleCapacity(int agents) const;

 private:
  Scenario() = default;
  EnvironmentConfig config_;
  GridMap map_;
  std::vector<Cell> deployment_cells_;
  std::vector<Cell> deployment_area_;
};

}  // namespace lakewatch
