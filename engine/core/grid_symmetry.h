// The eight symmetries of the square grid (the dihedral group D4): mirror the rows,
// mirror the columns, then swap rows and columns. A lake seen through one of them is
// another plausible lake with the same dynamics (the eight moves map onto themselves, a
// diagonal stays diagonal), so a network's Q values on the transformed observation are a
// second opinion on the same state. For a cell (r, c) of an H x W grid:
//   mirror rows:    r' = H - 1 - r        step (dr, dc) -> (-dr, dc)
//   mirror columns: c' = W - 1 - c        step (dr, dc) -> (dr, -dc)
//   transpose:      (r', c') = (c', r')   step (dr, dc) -> (dc, dr), grid W x H
// and the action with step g(d) is g's image of the action with step d (action.h).
#pragma once

#include <vector>

#include "core/cell.h"
#include "core/observation.h"

namespace lakewatch {

struct GridSymmetry {
  bool mirror_rows = false;
  bool mirror_cols = false;
  bool transpose = false;
  bool identity() const { return !mirror_rows && !mirror_cols && !transpose; }
};

// The first `count` symmetries: 1 (the identity), 4 (the identity and the three that keep
// the grid's shape: the mirrors and the half turn) or 8 (all of D4). Other counts are a
// programming error.
std::vector<GridSymmetry> GridSymmetries(int count);

// The image of a cell of a rows x cols grid.
Cell TransformCell(const GridSymmetry& g, const Cell& cell, int rows, int cols);
// The image of an action: the action whose unit step is g's image of the action's.
int TransformAction(const GridSymmetry& g, int action);
// `in` seen through g: every channel transformed cell by cell, the observer's cell moved,
// the SD and the budget left unchanged.
void TransformObservation(const GridSymmetry& g, const Observation& in, Observation& out);

}  // namespace lakewatch
