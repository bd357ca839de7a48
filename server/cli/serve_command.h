// `lakewatch serve`: the dashboard server (REST + WebSocket + the web frontend).
#pragma once

#include <ostream>

namespace lakewatch {

int ServeCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
