// `lakewatch mission`: runs one episode and prints its per-step metrics.
#pragma once

#include <ostream>

namespace lakewatch {

// Returns the process exit code: 0 on success, 2 on bad input.
int MissionCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
