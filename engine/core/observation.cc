#include "core/observation.h"

#include <algorithm>

#include "core/status.h"

namespace lakewatch {

void BuildObservation(const GridMap& map, const std::vector<double>& mean,
                      const std::vector<double>& channel2, const FleetView& fleet, int observer,
                      Observation& out, const std::vector<double>* uncertainty) {
  const int hw = map.size();
  LW_CHECK(observer >= 0 && observer < static_cast<int>(fleet.positions.size()));
  out.rows = map.rows();
  out.cols = map.cols();
  out.channels = uncertainty ? kObservationChannelsWithUncertainty : kObservationChannels;
  out.data.assign(static_cast<size_t>(out.channels) * hw, 0.0f);
  float* ch0 = out.data.data();
  float* ch1 = ch0 + hw;
  float* ch2 = ch1 + hw;
  float* ch3 = ch2 + hw;
  float* ch4 = ch3 + hw;
  for (int i = 0; i < hw; ++i) {
    ch0[i] = map.water()[i];
    ch1[i] = static_cast<float>(std::clamp(mean[i], 0.0, 1.0));
    ch2[i] = static_cast<float>(channel2[i]);
  }
  const int own = map.index(fleet.positions[observer]);
  ch3[own] = static_cast<float>(fleet.knowledge_values[observer]);
  for (size_t j = 0; j < fleet.positions.size(); ++j) {
    if (static_cast<int>(j) == observer || !fleet.active[j]) continue;
    ch4[map.index(fleet.positions[j])] = static_cast<float>(fleet.knowledge_values[j]);
  }
  ch4[own] = 0.0f;
  if (uncertainty) {
    LW_CHECK(static_cast<int>(uncertainty->size()) == hw);
    float* ch5 = ch4 + hw;
    for (int i = 0; i < hw; ++i) ch5[i] = static_cast<float>((*uncertainty)[i]);
  }
  out.sd = fleet.sds[observer];
  out.observer = fleet.positions[observer];
}

}  // namespace lakewatch
