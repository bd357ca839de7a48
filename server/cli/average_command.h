// `lakewatch average`: several networks' weights averaged into one policy (SWA).
#pragma once

#include <ostream>

namespace lakewatch {

int AverageCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
