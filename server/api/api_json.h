// The API's answers as JSON: the one place the typed records of mission_types.h and
// job_types.h become the documents REST clients and WebSocket subscribers read.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "api/job_types.h"
#include "api/list_query.h"
#include "api/mission_types.h"
#include "api/page.h"
#include "api/run_labels.h"
#include "core/status.h"

namespace lakewatch {

nlohmann::json ToJson(const Place& place);
// {"vehicle", "time", "cell", "value", "lon"?, "lat"?}: as field missions store readings.
nlohmann::json ToJson(const ReadingView& reading);
// {"t", "positions", "actions", "readings", "rewards", "active", "distances", "gp", "metrics"}.
nlohmann::json ToJson(const MissionStep& step);
nlohmann::json ToJson(const MissionView& mission);
nlohmann::json ToJson(const FieldPlan& plan);
nlohmann::json ToJson(const MissionSummary& summary);
nlohmann::json ToJson(const ReadingsReport& report);
nlohmann::json ToJson(const JobView& job);
nlohmann::json ToJson(const JobEvent& event);
// {"series", "episode", "return", ...}: a metric event's body.
nlohmann::json ToJson(const JobMetric& metric);
nlohmann::json ToJson(const ArtifactView& artifact);
nlohmann::json ToJson(const TrainedPolicy& policy);
// {"name", "tags", "notes", "archived"}.
nlohmann::json ToJson(const RunLabels& labels);
// A PATCH body: {"name"?, "tags"?, "notes"?, "archived"?}, each checked, anything else refused.
Result<RunLabelsEdit> ReadRunLabelsEdit(const nlohmann::json& body);

// {"items": [...], "next_page_token"?, "total"}.
template <typename T>
nlohmann::json ToJson(const CountedPage<T>& counted);

// {"items": [...], "next_page_token"?}.
template <typename T>
nlohmann::json ToJson(const Page<T>& page) {
  nlohmann::json items = nlohmann::json::array();
  for (const T& item : page.items) items.push_back(ToJson(item));
  nlohmann::json out = {{"items", items}};
  if (!page.next_page_token.empty()) out["next_page_token"] = page.next_page_token;
  return out;
}
template <typename T>
nlohmann::json ToJson(const CountedPage<T>& counted) {
  nlohmann::json out = ToJson(counted.page);
  out["total"] = counted.total;
  return out;
}

// The WebSocket message of a mission's step (`encoded`: the step's ToJson, when the caller
// has it already).
std::string StepMessage(const std::string& mission_id, const MissionStep& step, bool done);
std::string StepMessage(const std::string& mission_id, const nlohmann::json& encoded, bool done);

// The WebSocket messages of a job's topic: its state (with its whole record when a
// subscriber joins), its progress, and one of its events (`body_json`: the event's body).
std::string JobStateMessage(const std::string& job_id, JobState state, const std::string& reason,
                            const JobView* record = nullptr);
std::string JobProgressMessage(const std::string& job_id, int64_t done, int64_t total,
                               const std::optional<JobPace>& pace);
std::string JobEventMessage(const std::string& job_id, const std::string& kind,
                            const std::string& body_json);

}  // namespace lakewatch
