// The Dueling Q network of the paper's Fig. 6 (spec §8): three 3x3 convolutions
// with ReLU, a linear layer to 1024 (no activation), a linear layer to 255 with
// ReLU, the observer's raw SD appended (256), two 256-wide ReLU layers, then the
// dueling heads  Q(s, a) = V(s) + A(s, a) - mean_a A(s, a)  (Eq. 16).
//
// Two architectures:
//   "paper"   stride-1 convolutions 5 -> 64 -> 32 -> 16 (26 624 features on Ypacarai,
//             27.7 M parameters; about 0.55 s per batch-128 update on one core here)
//   "compact" (default) stride-2 convolutions 5 -> 16 -> 32 -> 16, which shrink the
//             map 8x before the dense layers (6 x 3 x 16 = 288 features on Ypacarai,
//             0.73 M parameters): a batch-128 update takes 37 ms on one core here
//             instead of about 1 s, so training fits this 2-core CPU machine.
//             Everything after the convolutions is the paper's.
// Only this library's .cc files include torch; headers stay torch-free.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/action_mask.h"
#include "core/status.h"

namespace lakewatch {

struct QNetworkSpec {
  std::string architecture = "compact";  // "compact" or "paper"
  int rows = 58;
  int cols = 38;

  // Checks the name and that the convolutions leave a positive map.
  Status Validate() const;
  int64_t feature_count() const;  // width of the flattened convolution output
};

}  // namespace lakewatch
