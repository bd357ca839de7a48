// `lakewatch figures`: the paper's chart figures from an evaluation's JSON.
#pragma once

#include <ostream>

namespace lakewatch {

int FiguresCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
