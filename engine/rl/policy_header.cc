#include "rl/policy_header.h"

#include <fstream>

#include "core/foveated_view.h"

namespace lakewatch {

std::string PolicyHeaderLine(const QNetworkSpec& spec, int64_t parameters) {
  if (spec.map_agnostic())
    return "lakewatch-ddqn v2 architecture=" + spec.architecture + " input=foveated-" +
           std::to_string(FoveatedChannels(spec.observation_channels())) + "x" +
           std::to_string(kFoveatedWindow) + "x" + std::to_string(kFoveatedWindow) +
           (spec.reads_budget() ? "+budget" : "") + " parameters=" + std::to_string(parameters);
  return "lakewatch-ddqn v1 architecture=" + spec.architecture +
         " rows=" + std::to_string(spec.rows) + " cols=" + std::to_string(spec.cols) +
         " parameters=" + std::to_string(parameters);
}

std::string PolicyHeaderField(const std::string& line, const std::string& key) {
  const std::string tag = " " + key + "=";
  const size_t at = line.find(tag);
  if (at == std::string::npos) return "";
  const size_t from = at + tag.size();
  return line.substr(from, line.find(' ', from) - from);
}

Result<PolicyHeader> ReadPolicyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot open policy file");
  std::string line;
  std::getline(in, line);
  return ParsePolicyHeader(line, path);
}

Result<PolicyHeader> ParsePolicyHeader(const std::string& line, const std::string& path) {
  PolicyHeader h;
  h.architecture = PolicyHeaderField(line, "architecture");
  if (line.rfind("lakewatch-ddqn ", 0) != 0 || h.architecture.empty())
    return Status::InvalidArgument(path + ": not a Lakewatch policy file");
  QNetworkSpec spec;
  spec.architecture = h.architecture;
  h.map_agnostic = spec.map_agnostic();
  if (!h.map_agnostic) {
    const std::string rows = PolicyHeaderField(line, "rows"),
                      cols = PolicyHeaderField(line, "cols");
    if (rows.empty() || cols.empty() || rows.size() > 6 || cols.size() > 6 ||
        rows.find_first_not_of("0123456789") != std::string::npos ||
        cols.find_first_not_of("0123456789") != std::string::npos)
      return Status::InvalidArgument(path + ": the policy file's header names no map size");
    h.rows = std::stoi(rows);
    h.cols = std::stoi(cols);
  }
  spec.rows = h.rows, spec.cols = h.cols;
  h.input = spec.InputDescription();
  return h;
}

Status PolicyFitsMap(const PolicyHeader& h, const std::string& path, const GridMap& map) {
  if (h.map_agnostic || (h.rows == map.rows() && h.cols == map.cols())) return Status::Ok();
  return Status::InvalidArgument(
      path + ": the policy was trained for maps of " + std::to_string(h.rows) + "x" +
      std::to_string(h.cols) + " cells (its " + h.architecture +
      " network takes the whole map as input), so it cannot plan on map \"" + map.name() + "\" (" +
      std::to_string(map.rows()) + "x" + std::to_string(map.cols()) +
      "); use a map-agnostic policy (the bundled ddqn, network foveated) or "
      "train one for this map");
}

}  // namespace lakewatch
