// The first line of a policy file: what the network is and what it is fed, so that another
// network is refused by name before any weights are read (the parameter count catches a
// change of layer widths). Map-fixed networks name the map size they take (v1), the
// map-agnostic ones their input (v2):
//   lakewatch-ddqn v1 architecture=egocentric rows=58 cols=38 parameters=732376
//   lakewatch-ddqn v2 architecture=foveated input=foveated-25x15x15 parameters=858168
//   lakewatch-ddqn v2 architecture=foveated-sigma input=foveated-30x15x15 parameters=859608
#pragma once

#include <cstdint>
#include <string>

#include "core/grid_map.h"
#include "core/status.h"
#include "rl/q_network.h"

namespace lakewatch {

// What a policy file's first line says of its network.
struct PolicyHeader {
  std::string architecture;
  bool map_agnostic = false;
  int rows = 0, cols = 0;  // the map size a map-fixed network takes
  std::string input;       // what the network is fed, in words
};

// The header line a network of `spec` with `parameters` weights is saved under.
std::string PolicyHeaderLine(const QNetworkSpec& spec, int64_t parameters);
// The value of " key=" in a header line, or "" when absent.
std::string PolicyHeaderField(const std::string& line, const std::string& key);

Result<PolicyHeader> ReadPolicyHeader(const std::string& path);
// The same from the file's first line; `what` (the path) begins each message.
Result<PolicyHeader> ParsePolicyHeader(const std::string& line, const std::string& what);
// Whether the policy can plan on `map`; the message (after "path: ") says which map, what
// the policy takes and what to do instead.
Status PolicyFitsMap(const PolicyHeader& header, const std::string& path, const GridMap& map);

}  // namespace lakewatch
