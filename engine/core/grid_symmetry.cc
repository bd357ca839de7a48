#include "core/grid_symmetry.h"

#include "core/action.h"
#include "core/status.h"

namespace lakewatch {

std::vector<GridSymmetry> GridSymmetries(int count) {
  LW_CHECK(count == 1 || count == 4 || count == 8);
  std::vector<GridSymmetry> all;
  for (bool transpose : {false, true})
    for (bool mirror_rows : {false, true})
      for (bool mirror_cols : {false, true}) all.push_back({mirror_rows, mirror_cols, transpose});
  all.resize(count);
  return all;
}

Cell TransformCell(const GridSymmetry& g, const Cell& cell, int rows, int cols) {
  Cell out{g.mirror_rows ? rows - 1 - cell.row : cell.row,
           g.mirror_cols ? cols - 1 - cell.col : cell.col};
  if (g.transpose) out = {out.col, out.row};
  return out;
}

int TransformAction(const GridSymmetry& g, int action) {
  Cell step = ActionUnitStep(action);
  if (g.mirror_rows) step.row = -step.row;
  if (g.mirror_cols) step.col = -step.col;
  if (g.transpose) step = {step.col, step.row};
  for (int a = 0; a < kActionCount; ++a)
    if (ActionUnitStep(a) == step) return a;
  LW_CHECK(false);  // the eight unit steps are closed under D4
  return action;
}

void TransformObservation(const GridSymmetry& g, const Observation& in, Observation& out) {
  const int rows = in.rows, cols = in.cols;
  out.rows = g.transpose ? cols : rows;
  out.cols = g.transpose ? rows : cols;
  out.channels = in.channels;
  out.data.assign(in.data.size(), 0.0f);
  out.sd = in.sd;
  out.budget_left = in.budget_left;
  out.observer = TransformCell(g, in.observer, rows, cols);
  const size_t plane = static_cast<size_t>(rows) * cols;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Cell to = TransformCell(g, {r, c}, rows, cols);
      const size_t from_index = static_cast<size_t>(r) * cols + c;
      const size_t to_index = static_cast<size_t>(to.row) * out.cols + to.col;
      for (int ch = 0; ch < in.channels; ++ch)
        out.data[ch * plane + to_index] = in.data[ch * plane + from_index];
    }
}

}  // namespace lakewatch
