// A grid cell. Row grows to the south, col grows to the east (docs/architecture.md).
#pragma once

#include <functional>

namespace lakewatch {

struct Cell {
  int row = 0;
  int col = 0;
  friend bool operator==(const Cell& a, const Cell& b) { return a.row == b.row && a.col == b.col; }
  friend bool operator!=(const Cell& a, const Cell& b) { return !(a == b); }
  friend bool operator<(const Cell& a, const Cell& b) {
    return a.row != b.row ? a.row < b.row : a.col < b.col;
  }
};

// Squared Euclidean distance in cells.
inline int SquaredDistance(const Cell& a, const Cell& b) {
  const int dr = a.row - b.row;
  const int dc = a.col - b.col;
  return dr * dr + dc * dc;
}

}  // namespace lakewatch
