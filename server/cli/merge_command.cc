#include "cli/merge_command.h"

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"
#include "evaluation/partial_result.h"

namespace lakewatch {

int MergeCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("merge",
                "Merges the partial results of a sharded evaluation (lakewatch evaluate --shard\n"
                "I/N --partial PART) into the tables, JSON and CSV the unsharded run makes; every\n"
                "mean and CI95 is recomputed from the per-episode values. Parts of another run,\n"
                "a missing shard and a duplicated shard are refused by name.");
  flags.Add("json", "PATH", "write the merged results as JSON (atomically)");
  flags.Add("csv", "PATH", "write per-step metrics of every episode as CSV (atomically)");
  flags.AllowPositional("PART... [--json OUT] [--csv OUT]");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  Status st = Status::Ok();
  std::vector<NamedPartial> parts;
  for (const std::string& path : flags.Positional()) {
    Result<nlohmann::json> j = ReadJsonFile(path, "partial result");
    if (!j.ok()) return fail(j.message());
    parts.push_back({path, j.take()});
  }
  if (parts.empty()) return fail("merge: give the partial results to merge (PART...)");
  if (parts[0].json.is_object() && parts[0].json.contains("lakewatch_partial_sweep")) {
    // A sweep: every file holds one partial per point; merge point by point.
    const size_t points = parts[0].json.value("points", nlohmann::json::array()).size();
    nlohmann::json results = nlohmann::json::array();
    for (size_t k = 0; k < points; ++k) {
      std::vector<NamedPartial> of_point;
      nlohmann::json values;
      for (const NamedPartial& p : parts) {
        const nlohmann::json& list = p.json.value("points", nlohmann::json::array());
        if (!p.json.contains("lakewatch_partial_sweep") || list.size() != points)
          return fail(p.name + ": not a part of the same sweep as " + parts[0].name);
        values = list[k].at("values");
        of_point.push_back({p.name, list[k].at("partial")});
      }
      Result<EvaluationResult> merged = MergePartials(of_point);
      if (!merged.ok()) return fail("sweep point " + values.dump() + ": " + merged.message());
      out << "## sweep point " << values.dump() << "\n\n" << MarkdownTables(merged.value()) << "\n";
      results.push_back({{"values", values}, {"result", ToJson(merged.value())}});
    }
    if (flags.Has("json")) {
      st =
          WriteFileAtomically(flags.Get("json"), nlohmann::json{{"sweep", results}}.dump(1) + "\n");
      if (!st.ok()) return fail(st.message());
      out << "wrote " << flags.Get("json") << "\n";
    }
    return 0;
  }
  Result<EvaluationResult> merged = MergePartials(parts);
  if (!merged.ok()) return fail(merged.message());
  out << "merge: " << parts.size() << " shards, " << merged.value().episodes.size()
      << " episodes\n\n"
      << MarkdownTables(merged.value());
  if (flags.Has("json")) {
    st = WriteFileAtomically(flags.Get("json"), ToJson(merged.value()).dump(1) + "\n");
    if (!st.ok()) return fail(st.message());
    out << "\nwrote " << flags.Get("json") << "\n";
  }
  if (flags.Has("csv")) {
    st = WriteFileAtomically(flags.Get("csv"), PerStepCsv(merged.value()));
    if (!st.ok()) return fail(st.message());
    out << "wrote " << flags.Get("csv") << "\n";
  }
  return 0;
}

}  // namespace lakewatch
