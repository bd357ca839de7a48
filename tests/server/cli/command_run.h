// One lakewatch subcommand run in this process, its exit code and what it printed.
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace lakewatch::testing {

struct CommandRun {
  int code;
  std::string out, err;
};

// Calls `command` (e.g. TrainCommand) as `lakewatch NAME ARGS...`.
template <typename F>
CommandRun Call(F command, const char* name, std::vector<const char*> args) {
  args.insert(args.begin(), {"lakewatch", name});
  std::ostringstream out, err;
  const int code = command(static_cast<int>(args.size()), args.data(), out, err);
  return {code, out.str(), err.str()};
}

}  // namespace lakewatch::testing
