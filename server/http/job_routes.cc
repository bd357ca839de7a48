// The job routes: submit, list, stop, delete, logs, metrics, artifacts.
#include <fstream>

#include "api/api_json.h"
#include "common/identifier.h"
#include "http/api_server_impl.h"

namespace lakewatch {

using nlohmann::json;

Status ApiServer::Impl::SendEvents(const httplib::Request& req, httplib::Response& res,
                                   const std::string& kind) {
  int limit = 0;
  LW_ASSIGN_OR_RETURN(limit, ParseLimit(req.get_param_value("limit")));
  Page<JobEvent> page;
  LW_ASSIGN_OR_RETURN(
      page, jobs->Events(PathPart(req, 1), kind, req.get_param_value("page_token"), limit));
  SendJson(res, ToJson(page));
  return Status::Ok();
}

void ApiServer::Impl::AddJobRoutes() {
  const std::vector<Route> added = {
      {"POST",
       "/api/v1/jobs",
       "/api/v1/jobs",
       "Submit a job: {\"type\": \"train\" | \"evaluate\" | \"sweep\", \"spec\": {...}, "
       "\"submission_id\", \"executor\": \"local\" | \"slurm\", \"cluster\": {\"partition\", "
       "\"account\", \"time_limit\", \"cpus_per_task\", \"actors\"}, \"name\", \"tags\", "
       "\"notes\"}.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         JobRequest request{TrainJobSpec{}, "", "", {}, {}};
         LW_ASSIGN_OR_RETURN(request, ReadJobRequest(req.body, jobs->limits(), jobs->cluster()));
         bool created = false;
         JobView job;
         LW_ASSIGN_OR_RETURN(job, jobs->Create(request, &created));
         SendJson(res, ToJson(job), created ? 201 : 200);
         return Status::Ok();
       },
       {201, 200}},
      {"GET",
       "/api/v1/jobs",
       "/api/v1/jobs",
       "List jobs, a page at a time: in creation order or sorted by a column, filtered (type: "
       "train, evaluate or sweep; state; executor), searched; with how many pass (total).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         ListQuery query;
         LW_ASSIGN_OR_RETURN(query, ReadListQuery(req, JobStore::Columns()));
         if (auto type = query.equals.find("type");
             type != query.equals.end() && !JobTypeNamed(type->second))
           return Status::InvalidArgument("type: expected \"train\", \"evaluate\" or \"sweep\"");
         CountedPage<JobView> page;
         LW_ASSIGN_OR_RETURN(page, jobs->List(query));
         SendJson(res, ToJson(page));
         return Status::Ok();
       },
       {200},
       ListQueryParameters(JobStore::Columns())},
      {"PATCH", R"(/api/v1/jobs/([^/]+))", "/api/v1/jobs/{id}",
       "Label a job: {\"name\"?, \"tags\"?: [...], \"notes\"?, \"archived\"?}; answers the job.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         RunLabelsEdit edit;
         LW_ASSIGN_OR_RETURN(edit, ReadRunLabelsEdit(body));
         JobView job;
         LW_ASSIGN_OR_RETURN(job, jobs->Label(PathPart(req, 1), edit));
         SendJson(res, ToJson(job));
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/jobs/([^/]+))", "/api/v1/jobs/{id}",
       "A job: state, progress (done, total, rate, ETA), result.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         JobView job;
         LW_ASSIGN_OR_RETURN(job, jobs->Get(PathPart(req, 1)));
         SendJson(res, ToJson(job));
         return Status::Ok();
       }},
      {"DELETE",
       R"(/api/v1/jobs/([^/]+))",
       "/api/v1/jobs/{id}",
       "Delete a finished job and its files (409 unless SUCCEEDED, FAILED or STOPPED).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         LW_RETURN_IF_ERROR(jobs->Delete(PathPart(req, 1)));
         res.status = 204;
         return Status::Ok();
       },
       {204}},
      {"POST",
       R"(/api/v1/jobs/([^/]+)/stop)",
       "/api/v1/jobs/{id}/stop",
       "Ask a job to stop (202, best effort; 409 when already finished).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         JobStop stop;
         LW_ASSIGN_OR_RETURN(stop, jobs->Stop(PathPart(req, 1)));
         SendJson(res, {{"id", stop.id}, {"state", NameOf(stop.state)}, {"stop_requested", true}},
                  202);
         return Status::Ok();
       },
       {202}},
      {"GET", R"(/api/v1/jobs/([^/]+)/logs)", "/api/v1/jobs/{id}/logs",
       "The job's log lines (limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         return SendEvents(req, res, "log");
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/metrics)", "/api/v1/jobs/{id}/metrics",
       "The job's live metrics (training episodes and evaluations; limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         return SendEvents(req, res, "metric");
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts)", "/api/v1/jobs/{id}/artifacts",
       "The job's files: CSV, JSON, policies, checkpoints.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         std::vector<ArtifactView> artifacts;
         LW_ASSIGN_OR_RETURN(artifacts, jobs->Artifacts(PathPart(req, 1)));
         json items = json::array();
         for (const ArtifactView& a : artifacts) items.push_back(ToJson(a));
         SendJson(res, {{"items", items}});
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts/([^/]+))", "/api/v1/jobs/{id}/artifacts/{artifact}",
       "Download one artifact by id.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         ArtifactFile f;
         LW_ASSIGN_OR_RETURN(f, jobs->Artifact(PathPart(req, 1), PathPart(req, 2)));
         std::ifstream in(f.path, std::ios::binary);
         if (!in) return Status::NotFound("artifact " + PathPart(req, 2) + ": its file is gone");
         res.set_header("Content-Disposition", "attachment; filename=\"" + f.name + "\"");
         res.set_content(ReadWholeFile(f.path), f.content_type.c_str());
         return Status::Ok();
       }},
  };
  routes.insert(routes.end(), added.begin(), added.end());
}

}  // namespace lakewatch
