// FoveatedView: a fixed-size view of an observation, whatever the map's size, so
// that one network plans on any lake (beyond the paper, whose input is the map).
//
// The five channels of the observation (observation.h) are pooled around the
// observer at four scales s = 1, 2, 4, 8 (a 15 x 15 window of s x s blocks each,
// so the coarsest sees 60 cells either way), plus one global summary: the whole
// map squeezed into 15 x 15 blocks. For a block B of a channel c:
//   water, mean, knowledge (c = 0..2):  v = (1 / |B|) sum_{x in B} o_c(x)
//                                        (cells off the map count as land: 0)
//   observer, others (c = 3, 4):        v = max_{x in B} o_c(x)
// Max keeps a vehicle visible in a coarse block, where an average would dilute it.
// Block (i, j) at scale s covers rows r0 + (i - 7) s - s/2 .. + s - 1 around the
// observer's cell r0 (columns likewise); in the global summary, block (i, j) covers
// rows [floor(i H / 15), floor((i + 1) H / 15)) and likewise for the columns.
// The observer's cell is marked in the global summary's channel 3.
// An observation with the uncertainty plane (channel 5) gives six channels per level,
// the uncertainty averaged like the mean: 30 x 15 x 15 values in all.
#pragma once

#include <vector>

#include "core/observation.h"

namespace lakewatch {

inline constexpr int kFoveatedWindow = 15;
inline constexpr int kFoveatedScales[] = {1, 2, 4, 8};
inline constexpr int kFoveatedLevels = 5;  // the four scales and the global summary
// The view's planes and values for observations of `observation_channels` (5 or 6).
inline constexpr int FoveatedChannels(int observation_channels) {
  return kFoveatedLevels * observation_channels;
}
inline constexpr int FoveatedSize(int observation_channels) {
  return FoveatedChannels(observation_channels) * kFoveatedWindow * kFoveatedWindow;
}
inline constexpr int kFoveatedChannels = FoveatedChannels(kObservationChannels);  // 25
inline constexpr int kFoveatedSize = FoveatedSize(kObservationChannels);

// Fills out[0 .. FoveatedSize(o.channels)) as [level * o.channels + channel][i][j], levels
// in the order of kFoveatedScales then the global summary. The observer's cell is o.observer.
void BuildFoveatedView(const Observation& o, float* out);

// The block index of a cell `offset` rows (or columns) from the observer at scale s
// (floor division), and whether it falls inside the window.
inline int FoveatedBlock(int offset, int scale) {
  const int shifted = offset + scale / 2;
  const int q = shifted >= 0 ? shifted / scale : -((-shifted + scale - 1) / scale);
  return q + kFoveatedWindow / 2;
}

}  // namespace lakewatch
