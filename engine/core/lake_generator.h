// Generated lakes: plausible outlines for training one policy on many lakes, and a
// few named hold-out lakes that training can never draw.
//
// A lake is drawn from a seed: a grid of random size and aspect; a body made of a
// random spine (a polyline of 2-5 points, each with its own half-width) so shores
// bend and the outline is non-convex; 0-3 narrow arms (random walks of 1-2.5 cells
// half-width) off the spine; value noise on the shore; 0-4 islands; then the largest
// 4-connected water body, cropped to its bounding box with a land margin of one cell.
// Deployment cells: the 8 water cells nearest (by water path) to a random shore cell,
// as a launch point. Every step draws from the seed alone, so a lake is reproducible.
//
// Ponds are the small end: the same recipe on 14-30 cells a side and at least 80 water
// cells, so that training sees lakes a fleet's budget covers several times over.
//
// Hold-out by construction: training lakes take 32-bit seeds; ponds are drawn from seeds
// with the tag 0x504F4E44 ("POND") in their upper 32 bits, hold-out lakes with the tag
// 0x484F4C44 ("HOLD").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

struct LakeShape {
  int min_side = 24;  // grid rows and columns before cropping, cells
  int max_side = 96;
  double arm_rate = 1.0;     // mean number of narrow arms (0-3)
  double island_rate = 1.5;  // mean number of islands (0-4)
  int min_water = 150;       // fewer water cells: drawn again from the next sub-seed
};

// The training lake of `seed` (name "lake-<seed>").
GridMap GenerateLake(uint32_t seed, const LakeShape& shape = {});

// The training pond of `seed` (name "pond-<seed>"): PondShape(), a stream of its own.
LakeShape PondShape();
GridMap GeneratePond(uint32_t seed);

// The hold-out lakes, never drawn in training: name and shape.
struct HoldoutLake {
  std::string name;
  std::string description;
  LakeShape shape;
  uint32_t index;
};
const std::vector<HoldoutLake>& HoldoutLakes();

// A generated lake by name: "lake-<seed>" or "pond-<seed>" (a 32-bit seed) or a hold-out
// name.
// The message names what is wrong.
Result<GridMap> GeneratedLakeByName(const std::string& name);
bool IsGeneratedLakeName(const std::string& name);

}  // namespace lakewatch
