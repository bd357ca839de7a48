// Tiny inline maps for tests: '~' is water, '#' is land, one text row per grid row.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch::testing {

inline GridMap AsciiMap(const std::string& ascii, const std::string& name = "tiny") {
  std::vector<uint8_t> water;
  std::istringstream in(ascii);
  std::string line;
  int rows = 0, cols = -1;
  while (std::getline(in, line)) {
    const size_t a = line.find_first_not_of(" \t");
    if (a == std::string::npos) continue;
    line = line.substr(a);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (cols < 0) cols = static_cast<int>(line.size());
    LW_CHECK(static_cast<int>(line.size()) == cols);
    for (char c : line) water.push_back(c == '~');
    ++rows;
  }
  return GridMap(name, rows, cols, water);
}

// An open lake: a rows x cols grid of water with a two-cell land border.
inline GridMap OpenLake(int rows, int cols) {
  std::vector<uint8_t> water(rows * cols, 0);
  for (int r = 2; r < rows - 2; ++r)
    for (int c = 2; c < cols - 2; ++c) water[r * cols + c] = 1;
  return GridMap("open", rows, cols, water);
}

}  // namespace lakewatch::testing
