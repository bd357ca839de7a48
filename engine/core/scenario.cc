#include "core/scenario.h"

#include <algorithm>
#include <string>

#include "core/gp_model.h"

namespace lakewatch {

Result<Scenario> Scenario::Create(EnvironmentConfig config, GridMap map) {
  Status st = Validate(config);
  if (!st.ok()) return st;
  Scenario s;
  s.deployment_cells_ = config.fleet.deployment_cells.empty() ? map.deployment_cells()
                                                              : config.fleet.deployment_cells;
  for (size_t i = 0; i < s.deployment_cells_.size(); ++i) {
    const Cell& c = s.deployment_cells_[i];
    if (!map.IsWater(c))
      return Status::InvalidArgument(
          "fleet.deployment_cells[" + std::to_string(i) + "]: (" + std::to_string(c.row) + ", " +
          std::to_string(c.col) + ") is not a water cell of map " + map.name() +
          " (cells given for another map? leave fleet.deployment_cells out to "
          "start from the map's own launch cells)");
  }
  const int n = config.num_agents();
  const std::string need = std::to_string(n) + " agents";
  switch (config.fleet.deployment) {
    case Deployment::kFixed:
    case Deployment::kAssigned:
      if (static_cast<int>(s.deployment_cells_.size()) < n)
        return Status::InvalidArgument("fleet.deployment: map " + map.name() + " has " +
                                       std::to_string(s.deployment_cells_.size()) +
                                       " deployment cells for " + need +
                                       "; give fleet.deployment_cells or use \"random\"");
      break;
    case Deployment::kArea: {
      if (s.deployment_cells_.empty())
        return Status::InvalidArgument("fleet.deployment: \"area\" needs deployment cells on map " +
                                       map.name());
      // The 5x5 block centred on the floor of the deployment cells' mean
      // (rows 45..49, cols 27..31 on Ypacarai, as the reference).
      int sr = 0, sc = 0;
      for (const Cell& c : s.deployment_cells_) sr += c.row, sc += c.col;
      const int m = static_cast<int>(s.deployment_cells_.size());
      const Cell centre{sr / m, sc / m};
      for (int r = centre.row - 2; r <= centre.row + 2; ++r)
        for (int c = centre.col - 2; c <= centre.col + 2; ++c)
          if (map.IsWater({r, c})) s.deployment_area_.push_back({r, c});
      if (static_cast<int>(s.deployment_area_.size()) < n)
        return Status::InvalidArgument(
            "fleet.deployment: the deployment area has too few water cells for " + need);
      break;
    }
    case Deployment::kRandom:
      if (static_cast<int>(map.water_cells().size()) < n)
        return Status::InvalidArgument("fleet.deployment: map " + map.name() +
                                       " has fewer water cells than " + need);
      break;
  }
  // gp.refit_every 0: every step on the paper's lakes, every 10th on fine grids (config.h).
  if (config.gp.refit_every == 0)
    config.gp.refit_every =
        static_cast<int>(map.water_cells().size()) > kFineGridWaterCells ? 10 : 1;
  s.config_ = std::move(config);
  s.map_ = std::move(map);
  // gp.backend auto: the exact GP while its buffers fit kExactGpMemoryBytes (config.h).
  GpConfig& gp = s.config_.gp;
  if (gp.backend == GpBackend::kAuto)
    gp.backend = static_cast<double>(ExactGpMemoryBytes(gp, s.map_.water_cells().size(),
                                                        s.sample_capacity())) > kExactGpMemoryBytes
                     ? GpBackend::kSparse
                     : GpBackend::kExact;
  return s;
}

int Scenario::SampleCapacity(int agents) const {
  // One sample per cell and step at most (a cell keeps one sample: gp_model.h).
  return std::min<int>(static_cast<int>(map_.water_cells().size()),
                       agents * (config_.max_steps() + 1));
}

}  // namespace lakewatch
