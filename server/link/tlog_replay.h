// A boat's .tlog replayed into a field mission (docs/field-link.md): the readings its sensor
// sent, each at the position the boat last reported, read by the same VehicleLink that reads
// them live, so that a replay gives the mission exactly what the link would have posted.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "link/vehicle_link.h"

namespace lakewatch {

struct TlogReplay {
  std::vector<LinkReading> readings;  // in the log's order
  int records = 0;                    // packets in the log, both directions
  std::string torn;                   // why the reading stopped early, when it did
};

// The readings of `sensor` (a NAMED_VALUE_FLOAT name) in the .tlog's bytes; an error when the
// bytes are no .tlog at all.
Result<TlogReplay> ReplayTlog(const std::string& bytes, const std::string& sensor);

}  // namespace lakewatch
