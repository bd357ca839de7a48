#include "core/grid_symmetry.h"

#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "core/action.h"

namespace lakewatch {
namespace {

// Actions: 0..7 = S, SE, E, NE, N, NW, W, SW (action.h).
TEST(GridSymmetry, ActionsMapAsHandComputed) {
  const GridSymmetry rows{true, false, false}, cols{false, true, false}, swap{false, false, true};
  // Mirroring the rows turns south into north and keeps east and west.
  const int by_rows[kActionCount] = {4, 3, 2, 1, 0, 7, 6, 5};
  // Mirroring the columns turns east into west and keeps south and north.
  const int by_cols[kActionCount] = {0, 7, 6, 5, 4, 3, 2, 1};
  // Transposing: S (1, 0) -> (0, 1) = E; NE (-1, 1) -> (1, -1) = SW; SE and NW stay.
  const int by_swap[kActionCount] = {2, 1, 0, 7, 6, 5, 4, 3};
  for (int a = 0; a < kActionCount; ++a) {
    EXPECT_EQ(TransformAction(rows, a), by_rows[a]) << "action " << a;
    EXPECT_EQ(TransformAction(cols, a), by_cols[a]) << "action " << a;
    EXPECT_EQ(TransformAction(swap, a), by_swap[a]) << "action " << a;
  }
}

TEST(GridSymmetry, CellsMapAsHandComputed) {
  // A 5 x 7 grid: rows 0..4, columns 0..6.
  EXPECT_EQ(TransformCell({true, false, false}, {1, 2}, 5, 7), (Cell{3, 2}));
  EXPECT_EQ(TransformCell({false, true, false}, {1, 2}, 5, 7), (Cell{1, 4}));
  EXPECT_EQ(TransformCell({true, true, false}, {1, 2}, 5, 7), (Cell{3, 4}));
  EXPECT_EQ(TransformCell({false, false, true}, {1, 2}, 5, 7), (Cell{2, 1}));
  EXPECT_EQ(TransformCell({true, false, true}, {1, 2}, 5, 7), (Cell{2, 3}));
}

TEST(GridSymmetry, TheFirstFourKeepTheShapeAndAllEightDiffer) {
  ASSERT_EQ(GridSymmetries(1).size(), 1u);
  const GridSymmetry id = GridSymmetries(1)[0];
  EXPECT_FALSE(id.mirror_rows || id.mirror_cols || id.transpose);
  for (const GridSymmetry& g : GridSymmetries(4)) EXPECT_FALSE(g.transpose);
  std::set<std::tuple<bool, bool, bool>> seen;
  for (const GridSymmetry& g : GridSymmetries(8))
    seen.insert({g.mirror_rows, g.mirror_cols, g.transpose});
  EXPECT_EQ(seen.size(), 8u);
}

// The moves commute with every symmetry: moving then transforming lands where
// transforming then taking the transformed action does. This is what lets the planner
// read Q(g o, g a) as a value of action a.
TEST(GridSymmetry, MovesCommuteWithEverySymmetry) {
  const int rows = 9, cols = 6, length = 2;
  for (const GridSymmetry& g : GridSymmetries(8)) {
    const int out_rows = g.transpose ? cols : rows, out_cols = g.transpose ? rows : cols;
    std::set<int> images;
    for (int a = 0; a < kActionCount; ++a) {
      images.insert(TransformAction(g, a));
      EXPECT_EQ(ActionDistance(TransformAction(g, a), length), ActionDistance(a, length));
      for (int r = length; r < rows - length; ++r)
        for (int c = length; c < cols - length; ++c) {
          const Cell moved = TransformCell(g, ActionDestination({r, c}, a, length), rows, cols);
          const Cell via = ActionDestination(TransformCell(g, {r, c}, rows, cols),
                                             TransformAction(g, a), length);
          ASSERT_EQ(moved, via) << "action " << a << " from " << r << "," << c;
          ASSERT_GE(via.row, 0);
          ASSERT_GE(via.col, 0);
          ASSERT_LT(via.row, out_rows);
          ASSERT_LT(via.col, out_cols);
        }
    }
    EXPECT_EQ(images.size(), static_cast<size_t>(kActionCount));  // a permutation
  }
}

TEST(GridSymmetry, ObservationsMoveEveryChannelAndKeepTheScalars) {
  Observation o;
  o.rows = 3, o.cols = 4;
  o.data.resize(kObservationChannels * 12);
  for (size_t k = 0; k < o.data.size(); ++k) o.data[k] = static_cast<float>(k);
  o.observer = {0, 3};
  o.sd = 0.13, o.budget_left = 0.4;
  for (const GridSymmetry& g : GridSymmetries(8)) {
    Observation t;
    TransformObservation(g, o, t);
    EXPECT_EQ(t.rows, g.transpose ? 4 : 3);
    EXPECT_EQ(t.cols, g.transpose ? 3 : 4);
    EXPECT_EQ(t.observer, TransformCell(g, o.observer, 3, 4));
    EXPECT_EQ(t.sd, 0.13);
    EXPECT_EQ(t.budget_left, 0.4);
    for (int ch = 0; ch < kObservationChannels; ++ch)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
          const Cell to = TransformCell(g, {r, c}, 3, 4);
          ASSERT_EQ(t.at(ch, to.row, to.col), o.at(ch, r, c));
        }
  }
  // The half turn by hand: (0, 3) -> (2, 0); channel 1's cell (0, 3) holds 12 + 3 = 15.
  Observation half;
  TransformObservation({true, true, false}, o, half);
  EXPECT_EQ(half.observer, (Cell{2, 0}));
  EXPECT_EQ(half.at(1, 2, 0), 15.0f);
}

}  // namespace
}  // namespace lakewatch
