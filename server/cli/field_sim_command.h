// `lakewatch field-sim`: the field-mode simulator client (field_simulator.h) on the
// command line.
#pragma once

#include <ostream>

namespace lakewatch {

int FieldSimCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
