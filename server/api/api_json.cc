#include "api/api_json.h"

#include "core/episode_record_json.h"
#include "core/json_reader.h"

namespace lakewatch {

using nlohmann::json;

json ToJson(const Place& place) {
  json p = {{"cell", {place.cell.row, place.cell.col}}};
  if (place.lonlat) {
    p["lon"] = place.lonlat->lon;
    p["lat"] = place.lonlat->lat;
  }
  return p;
}

json ToJson(const MissionStep& step) {
  json j = StepToJson(step.record, false);
  if (step.field)
    j["metrics"] = {{"readings", step.field->readings},
                    {"mean_std", step.field->mean_std},
                    {"max_std", step.field->max_std}};
  return j;
}

json ToJson(const ReadingView& r) {
  json j = {{"vehicle", r.vehicle},
            {"time", r.time},
            {"cell", {r.cell.row, r.cell.col}},
            {"value", r.value}};
  if (r.where) {
    j["lon"] = r.where->lon;
    j["lat"] = r.where->lat;
  }
  return j;
}

json ToJson(const FieldPlan& plan) {
  json vehicles = json::array();
  for (const VehicleWaypoint& v : plan.vehicles) {
    json j = {{"name", v.name},
              {"index", v.index},
              {"active", v.active},
              {"retired", v.retired},
              {"position", ToJson(v.position)},
              {"distance", v.distance},
              {"budget_left", v.budget_left},
              {"waypoint", v.waypoint ? ToJson(*v.waypoint) : json()}};
    if (v.action) j["action"] = *v.action;
    json route = json::array();
    for (const RouteMove& m : v.route) {
      json move = ToJson(m.to);
      move["action"] = m.action;
      route.push_back(move);
    }
    j["route"] = route;
    vehicles.push_back(j);
  }
  return {{"mission", plan.mission}, {"t", plan.t},           {"revision", plan.revision},
          {"done", plan.done},       {"budget", plan.budget}, {"horizon", plan.horizon},
          {"vehicles", vehicles}};
}

json ToJson(const MissionView& m) {
  json agents = json::array();
  for (const AgentView& a : m.agents) {
    json j = {{"index", a.index},
              {"sd", a.sd},
              {"position", {a.position.row, a.position.col}},
              {"distance", a.distance},
              {"distance_left", a.distance_left},
              {"active", a.active},
              {"last_reward", a.last_reward},
              {"collisions", a.collisions}};
    if (a.field && m.field) {
      j["name"] = a.field->name;
      j["retired"] = a.field->retired;
      j["where"] = ToJson(a.field->where);
      j["last_reading"] = a.field->last_reading ? ToJson(*a.field->last_reading) : json();
      j["joined_at"] = a.field->joined_at;
    }
    agents.push_back(j);
  }
  json j = {{"id", m.id},
            {"mode", m.mode},
            {"spec", json::parse(m.spec_json)},
            {"state", NameOf(m.state)},
            {"t", m.t},
            {"done", m.done},
            {"map", {{"name", m.map_name}, {"rows", m.map_rows}, {"cols", m.map_cols}}},
            {"budget", m.budget},
            {"agents", agents},
            {"metrics", ToJson(m.last)["metrics"]}};
  if (!m.reason.empty()) j["reason"] = m.reason;
  if (!m.ended.empty()) j["ended"] = m.ended;
  if (m.field) {
    j["readings"] = m.field->readings;
    j["revision"] = m.field->revision;
    j["plan"] = m.field->plan ? ToJson(*m.field->plan) : json();
  }
  return j;
}

json ToJson(const RunLabels& labels) {
  return {{"name", labels.name},
          {"tags", labels.tags},
          {"notes", labels.notes},
          {"archived", labels.archived}};
}

Result<RunLabelsEdit> ReadRunLabelsEdit(const json& body) {
  if (!body.is_object()) return Status::InvalidArgument("body: expected a JSON object");
  LW_RETURN_IF_ERROR(JsonReader(body, "").OnlyKeys({"name", "tags", "notes", "archived"}));
  RunLabelsEdit edit;
  auto text = [&](const char* key, size_t most) -> Result<std::optional<std::string>> {
    if (!body.contains(key)) return std::optional<std::string>();
    const json& v = body[key];
    if (!v.is_string() || v.get<std::string>().size() > most ||
        v.get<std::string>().find('\r') != std::string::npos)
      return Status::InvalidArgument(std::string(key) + ": expected text of at most " +
                                     std::to_string(most) + " characters");
    return std::optional<std::string>(v.get<std::string>());
  };
  LW_ASSIGN_OR_RETURN(edit.name, text("name", 80));
  if (edit.name && edit.name->find('\n') != std::string::npos)
    return Status::InvalidArgument("name: expected one line");
  LW_ASSIGN_OR_RETURN(edit.notes, text("notes", 4000));
  if (body.contains("tags")) {
    const json& tags = body["tags"];
    if (!tags.is_array() || tags.size() > 16)
      return Status::InvalidArgument("tags: expected a list of at most 16 tags");
    std::vector<std::string> out;
    for (const json& t : tags) {
      const std::string tag = t.is_string() ? t.get<std::string>() : "";
      const bool ok = !tag.empty() && tag.size() <= 32 &&
                      tag.find_first_not_of(
                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                          "0123456789-_.:") == std::string::npos;
      if (!ok)
        return Status::InvalidArgument("tags: \"" + tag +
                                       "\" is not a tag (1 to 32 of letters, digits, - _ . :)");
      if (std::find(out.begin(), out.end(), tag) == out.end()) out.push_back(tag);
    }
    edit.tags = out;
  }
  if (body.contains("archived")) {
    if (!body["archived"].is_boolean())
      return Status::InvalidArgument("archived: expected true or false");
    edit.archived = body["archived"].get<bool>();
  }
  return edit;
}

json ToJson(const MissionSummary& s) {
  json j = {
      {"id", s.id},
      {"created", s.created},
      {"spec", json::parse(s.spec_json)},
      {"state", NameOf(s.state)},
      {"t", s.t},
      {"mode", s.mode},
      {"planner", s.planner},
      {"map", s.map},
      {"policy", s.policy},
      {"rmse", s.rmse ? json(*s.rmse) : json()},
      {"peak", s.peak ? json(*s.peak) : json()},
      {"updated", s.last_step ? json(*s.last_step) : json()},
      {"duration_s", s.first_step && s.last_step ? json(*s.last_step - *s.first_step) : json()}};
  j.update(ToJson(s.labels));
  return j;
}

json ToJson(const ReadingsReport& r) {
  json items = json::array();
  for (const ReadingOutcome& o : r.items) {
    json item = {{"index", o.index}, {"status", o.status}};
    if (o.status == "refused") item["reason"] = o.reason;
    items.push_back(item);
  }
  return {{"accepted", r.accepted},
          {"duplicates", r.duplicates},
          {"refused", r.refused},
          {"items", items},
          {"t", r.t},
          {"revision", r.revision},
          {"done", r.done}};
}

json ToJson(const JobView& job) {
  json j = {{"id", job.id},
            {"type", NameOf(job.type)},
            {"spec", json::parse(job.spec_json)},
            {"state", NameOf(job.state)},
            {"created", job.created}};
  if (job.submission_id) j["submission_id"] = *job.submission_id;
  if (job.reason) j["reason"] = *job.reason;
  if (job.started) j["started"] = *job.started;
  if (job.finished) j["finished"] = *job.finished;
  json progress = {{"done", job.done}, {"total", job.total}};
  if (job.rate_per_s) progress["rate_per_s"] = *job.rate_per_s;
  if (job.eta_s) progress["eta_s"] = *job.eta_s;
  j["progress"] = progress;
  if (job.result_json) j["result"] = json::parse(*job.result_json);
  j["executor"] = job.executor;
  if (job.cluster)
    j["cluster"] = {{"slurm_job_id", job.cluster->slurm_job_id},
                    {"slurm_state", job.cluster->slurm_state},
                    {"slurm_reason", job.cluster->slurm_reason},
                    {"attempt", job.cluster->attempt}};
  j.update(ToJson(job.labels));
  return j;
}

json ToJson(const JobEvent& e) {
  return {{"seq", e.seq}, {"time", e.time}, {"body", json::parse(e.body_json)}};
}

json ToJson(const JobMetric& m) {
  json j = {{"series", m.series == JobMetric::Series::kTrain ? "train" : "eval"},
            {"episode", m.episode},
            {"return", m.episode_return}};
  const std::pair<const char*, const std::optional<double>*> fields[] = {
      {"loss", &m.loss},
      {"epsilon", &m.epsilon},
      {"beta", &m.beta},
      {"length", &m.length},
      {"actor", &m.actor},
      {"rmse_100", &m.rmse_100},
      {"wrmse_peaks_100", &m.wrmse_peaks_100}};
  for (const auto& [name, value] : fields)
    if (*value) j[name] = **value;
  if (m.point) j["point"] = *m.point;
  return j;
}

json ToJson(const ArtifactView& a) {
  return {{"id", a.id},
          {"name", a.name},
          {"content_type", a.content_type},
          {"bytes", a.bytes},
          {"url", a.url}};
}

json ToJson(const TrainedPolicy& p) {
  json j = {{"name", p.name},
            {"source", p.source},
            {"config", json::parse(p.config_json)},
            {"metrics", json::parse(p.metrics_json)}};
  if (!p.title.empty()) j["title"] = p.title;
  return j;
}

std::string StepMessage(const std::string& mission_id, const MissionStep& step, bool done) {
  return StepMessage(mission_id, ToJson(step), done);
}

std::string StepMessage(const std::string& mission_id, const json& encoded, bool done) {
  return json{{"type", "step"},
              {"mission", mission_id},
              {"t", encoded.at("t")},
              {"done", done},
              {"step", encoded}}
      .dump();
}

std::string JobStateMessage(const std::string& job_id, JobState state, const std::string& reason,
                            const JobView* record) {
  json message = {{"type", "state"}, {"job", job_id}, {"state", NameOf(state)}};
  if (!reason.empty()) message["reason"] = reason;
  if (record) message["job_record"] = ToJson(*record);
  return message.dump();
}

std::string JobProgressMessage(const std::string& job_id, int64_t done, int64_t total,
                               const std::optional<JobPace>& pace) {
  json message = {{"type", "progress"}, {"job", job_id}, {"done", done}, {"total", total}};
  if (pace) {
    message["rate_per_s"] = pace->rate_per_s;
    message["eta_s"] = pace->eta_s;
  }
  return message.dump();
}

std::string JobEventMessage(const std::string& job_id, const std::string& kind,
                            const std::string& body_json) {
  return json{{"type", kind}, {"job", job_id}, {"body", json::parse(body_json)}}.dump();
}

}  // namespace lakewatch
