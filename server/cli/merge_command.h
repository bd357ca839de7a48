// `lakewatch merge`: a sharded evaluation's partial results into its tables and JSON.
#pragma once

#include <ostream>

namespace lakewatch {

int MergeCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
