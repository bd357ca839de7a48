#include "core/action.h"

#include <cmath>

#include "core/status.h"

namespace lakewatch {

namespace {
// (round(cos(k pi/4)), round(sin(k pi/4))) for k = 0..7, written out.
constexpr std::array<Cell, kActionCount> kUnitSteps = {{
    {1, 0},    // 0 S
    {1, 1},    // 1 SE
    {0, 1},    // 2 E
    {-1, 1},   // 3 NE
    {-1, 0},   // 4 N
    {-1, -1},  // 5 NW
    {0, -1},   // 6 W
    {1, -1},   // 7 SW
}};
constexpr std::array<std::string_view, kActionCount> kNames = {"S", "SE", "E", "NE",
                                                               "N", "NW", "W", "SW"};
}  // namespace

Cell ActionUnitStep(int action) {
  LW_CHECK(action >= 0 && action < kActionCount);
  return kUnitSteps[action];
}

Cell ActionDestination(const Cell& from, int action, int movement_length) {
  const Cell step = ActionUnitStep(action);
  return {from.row + step.row * movement_length, from.col + step.col * movement_length};
}

double ActionDistance(int action, int movement_length) {
  LW_CHECK(action >= 0 && action < kActionCount);
  return (action % 2 == 0) ? movement_length : movement_length * std::sqrt(2.0);
}

double ActionCost(int action) {
  LW_CHECK(action >= 0 && action < kActionCount);
  return (action % 2 == 0) ? 1.0 : std::sqrt(2.0);
}

std::string_view ActionName(int action) {
  LW_CHECK(action >= 0 && action < kActionCount);
  return kNames[action];
}

int ActionTowards(const Cell& from, const Cell& to) {
  const int dr = to.row - from.row, dc = to.col - from.col;
  if (dr == 0 && dc == 0) return 0;
  const double k = std::round(std::atan2(static_cast<double>(dc), static_cast<double>(dr)) /
                              (std::acos(-1.0) / 4.0));
  return ((static_cast<int>(k) % kActionCount) + kActionCount) % kActionCount;
}

}  // namespace lakewatch
