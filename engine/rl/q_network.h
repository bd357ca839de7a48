// The Dueling Q network of the paper's Fig. 6 (docs/implementation-notes.md §8): three 3x3
// convolutions with ReLU, a linear layer to 1024 (no activation), a linear layer to 255 with ReLU,
// the observer's raw SD appended (256), two 256-wide ReLU layers, then the dueling heads  Q(s, a) =
// V(s) + A(s, a) - mean_a A(s, a)  (Eq. 16).
//
// Two architectures:
//   "paper"   stride-1 convolutions 5 -> 64 -> 32 -> 16 (26 624 features on Ypacarai,
//             27.7 M parameters; about 0.55 s per batch-128 update on one core here)
//   "compact" stride-2 convolutions 5 -> 16 -> 32 -> 16, which shrink the
//             map 8x before the dense layers (6 x 3 x 16 = 288 features on Ypacarai,
//             0.73 M parameters): a batch-128 update takes 37 ms on one core here
//             instead of about 1 s, so training fits this 2-core CPU machine.
//             Everything after the convolutions is the paper's.
//   "egocentric" (default) the compact network fed a view re-centred on the observer: the 5 x H x W
//             input is shifted so that the observer's cell sits at (H/2, W/2), cells shifted
//             in from outside the map are 0 (like land). The convolutions then see every
//             agent's surroundings at the same place, so what is learnt near one cell holds
//             near every cell; with the map-fixed input the dense layers must learn it per
//             cell, which the paper's 60 000 GPU episodes could afford and this machine cannot.
//             The far side of the lake beyond H/2 rows or W/2 columns drops out of view.
//   "foveated" the map-agnostic network: its input is the 25 x 15 x 15 foveated view
//             (foveated_view.h: the five channels pooled around the observer at scales
//             1, 2, 4, 8 and a global summary), whatever the map's size, so one set of
//             weights plans on any lake. Convolutions 25 -> 32 (3x3, padding 1) -> 32
//             (3x3, stride 2) -> 16 (3x3): 16 x 5 x 5 = 400 features; the dense layers
//             after them are the paper's.
//   "foveated-clock" the foveated network that also reads the share of the observer's
//             distance budget left (Observation::budget_left), appended beside the SD:
//             the first 256-wide layer takes 257 inputs. An agent's episode ends when its
//             budget is spent, so the value of covering versus exploiting depends on the time
//             left, which the foveated view alone does not show.
//   "foveated-sigma" the foveated network that also reads the GP's uncertainty (observation.h,
//             channel 5) beside the knowledge map: a 30 x 15 x 15 view, conv1 30 -> 32, the rest
//             as "foveated". The reward pays for lowering the uncertainty (R_sigma, Eq. 12) and
//             O_K does not show where it is high; on a small pond, where the peaks are found
//             early, the foveated network keeps its best sensor on them and a random walker's
//             even coverage maps the pond better.
// Only this library's .cc files include torch; headers stay torch-free.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/action_mask.h"
#include "core/cell.h"
#include "core/status.h"

namespace lakewatch {

struct QNetworkSpec {
  // "egocentric", "compact", "paper", "foveated", "foveated-clock" or "foveated-sigma"
  std::string architecture = "egocentric";
  int rows = 58;  // the map's size (map-fixed architectures only)
  int cols = 38;

  // Checks the name and that the convolutions leave a positive map.
  Status Validate() const;
  int64_t feature_count() const;  // width of the flattened convolution output
  bool egocentric() const { return architecture == "egocentric"; }
  // The input does not depend on the map: one policy plans on any lake.
  bool map_agnostic() const {
    return architecture == "foveated" || reads_budget() || reads_uncertainty();
  }
  // Fed the observer's budget left beside its SD.
  bool reads_budget() const { return architecture == "foveated-clock"; }
  // Fed the uncertainty plane beside the five channels of the paper.
  bool reads_uncertainty() const { return architecture == "foveated-sigma"; }
  // Channels of the observation it is fed (observation.h): 5, or 6 with the uncertainty.
  int observation_channels() const;
  // The scalars appended after the 255-wide layer: the SD, and the budget left if read.
  int scalar_count() const { return reads_budget() ? 2 : 1; }
  // What the network is fed, in words (for messages and GET /policies).
  std::string InputDescription() const;
};

// The egocentric view of one decoded observation (5 x rows x cols at `in`, the same at `out`):
//   out(ch, i, j) = in(ch, i + center.row - rows/2, j + center.col - cols/2), 0 outside.
void EgocentricView(const float* in, int rows, int cols, Cell center, float* out);

}  // namespace lakewatch
