// `lakewatch evaluate`: planners x fleets x episodes, as the paper's Table 4.
#pragma once

#include <ostream>

namespace lakewatch {

int EvaluateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
