// The 8 actions. Action k has angle k*pi/4; the move is
//   (round(cos(k pi/4)), round(sin(k pi/4))) * movement_length  in (row, col)
// so 0..7 = S, SE, E, NE, N, NW, W, SW (docs/implementation-notes.md §3; paper §III-A).
#pragma once

#include <array>
#include <string_view>

#include "core/cell.h"

namespace lakewatch {

inline constexpr int kActionCount = 8;

// The unit step of action k in (row, col): each component in {-1, 0, 1}.
Cell ActionUnitStep(int action);

// Destination of `action` from `from` with moves of `movement_length` cells.
Cell ActionDestination(const Cell& from, int action, int movement_length);

// Euclidean length of the intended move: L for straight (even) actions,
// L*sqrt(2) for diagonal (odd) ones. Spent even when the move is blocked.
double ActionDistance(int action, int movement_length);

// The action whose direction is nearest to the move from -> to (for moves that did not
// come from an action: a vehicle's reported position). k = round(atan2(dcol, drow) / (pi/4))
// mod 8; 0 when to == from.
int ActionTowards(const Cell& from, const Cell& to);

// The reverse direction, (a + 4) mod 8.
inline int ReverseAction(int action) { return (action + 4) % kActionCount; }

// Reward divisor of docs/implementation-notes.md §6: 1 for straight actions, sqrt(2) for diagonal
// ones.
double ActionCost(int action);

std::string_view ActionName(int action);

}  // namespace lakewatch
