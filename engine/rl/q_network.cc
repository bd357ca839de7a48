#include "rl/q_network.h"

#include <algorithm>

#include "core/observation.h"

namespace lakewatch {

namespace {
// Spatial size after three 3x3 valid convolutions with the given stride.
int64_t After(int64_t n, int stride) {
  for (int k = 0; k < 3; ++k) n = (n - 3) / stride + 1;
  return n;
}
int StrideOf(const std::string& architecture) { return architecture == "paper" ? 1 : 2; }
}  // namespace

Status QNetworkSpec::Validate() const {
  if (architecture != "paper" && architecture != "compact" && architecture != "egocentric" &&
      !map_agnostic())
    return Status::InvalidArgument(
        "network.architecture: \"" + architecture +
        "\" is not one of compact, egocentric, foveated, foveated-clock, "
        "foveated-sigma, paper");
  if (map_agnostic()) return Status::Ok();
  const int s = StrideOf(architecture);
  if (rows < 7 || cols < 7 || After(rows, s) < 1 || After(cols, s) < 1)
    return Status::InvalidArgument("network: a " + std::to_string(rows) + "x" +
                                   std::to_string(cols) + " map is too small for the " +
                                   architecture + " network");
  return Status::Ok();
}

std::string QNetworkSpec::InputDescription() const {
  if (reads_budget())
    return "a 15x15 view at 4 scales around the vehicle, a map summary and the distance budget "
           "left (any map)";
  if (reads_uncertainty())
    return "a 15x15 view at 4 scales around the vehicle and a map summary, the model's "
           "uncertainty included (any map)";
  if (map_agnostic())
    return "a 15x15 view at 4 scales around the vehicle and a map summary (any map)";
  return "the whole " + std::to_string(rows) + "x" + std::to_string(cols) + " map (" +
         (egocentric() ? "centred on the vehicle" : "fixed") + "; only maps of that size)";
}

int QNetworkSpec::observation_channels() const {
  return reads_uncertainty() ? kObservationChannelsWithUncertainty : kObservationChannels;
}

int64_t QNetworkSpec::feature_count() const {
  if (map_agnostic()) return 16 * 5 * 5;
  const int s = StrideOf(architecture);
  return 16 * After(rows, s) * After(cols, s);
}

void EgocentricView(const float* in, int rows, int cols, Cell center, float* out) {
  const int hw = rows * cols;
  const int dr = center.row - rows / 2, dc = center.col - cols / 2;
  std::fill(out, out + kObservationChannels * hw, 0.0f);
  for (int ch = 0; ch < kObservationChannels; ++ch)
    for (int i = 0; i < rows; ++i) {
      const int r = i + dr;
      if (r < 0 || r >= rows) continue;
      for (int j = 0; j < cols; ++j) {
        const int c = j + dc;
        if (c >= 0 && c < cols) out[ch * hw + i * cols + j] = in[ch * hw + r * cols + c];
      }
    }
}

}  // namespace lakewatch
