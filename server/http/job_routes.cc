// The job routes: submit, list, stop, delete, logs, metrics, artifacts.
#include <fstream>

#include "common/api_error.h"
#include "common/identifier.h"
#include "http/api_server_impl.h"

namespace lakewatch {

using nlohmann::json;

void ApiServer::Impl::AddJobRoutes() {
  const std::vector<Route> added = {
      {"POST",
       "/api/v1/jobs",
       "/api/v1/jobs",
       "Submit a job: {\"type\": \"train\" | \"evaluate\" | \"sweep\", \"spec\": {...}, "
       "\"submission_id\"}.",
       [this](const httplib::Request& req, httplib::Response& res) {
         bool created = false;
         const json j = jobs->Create(ParseBody(req), &created);
         SendJson(res, j, created ? 201 : 200);
       },
       {201, 200}},
      {"GET", "/api/v1/jobs", "/api/v1/jobs", "List jobs (limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->List(ParseLimit(req.get_param_value("limit")),
                                  req.get_param_value("page_token")));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+))", "/api/v1/jobs/{id}",
       "A job: state, progress (done, total, rate, ETA), result.",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Get(PathPart(req, 1)));
       }},
      {"DELETE",
       R"(/api/v1/jobs/([^/]+))",
       "/api/v1/jobs/{id}",
       "Delete a finished job and its files (409 unless SUCCEEDED, FAILED or STOPPED).",
       [this](const httplib::Request& req, httplib::Response& res) {
         jobs->Delete(PathPart(req, 1));
         res.status = 204;
       },
       {204}},
      {"POST",
       R"(/api/v1/jobs/([^/]+)/stop)",
       "/api/v1/jobs/{id}/stop",
       "Ask a job to stop (202, best effort; 409 when already finished).",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Stop(PathPart(req, 1)), 202);
       },
       {202}},
      {"GET", R"(/api/v1/jobs/([^/]+)/logs)", "/api/v1/jobs/{id}/logs",
       "The job's log lines (limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Events(PathPart(req, 1), "log",
                                    ParsePageToken(req.get_param_value("page_token")),
                                    ParseLimit(req.get_param_value("limit"))));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/metrics)", "/api/v1/jobs/{id}/metrics",
       "The job's live metrics (training episodes and evaluations; limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Events(PathPart(req, 1), "metric",
                                    ParsePageToken(req.get_param_value("page_token")),
                                    ParseLimit(req.get_param_value("limit"))));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts)", "/api/v1/jobs/{id}/artifacts",
       "The job's files: CSV, JSON, policies, checkpoints.",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Artifacts(PathPart(req, 1)));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts/([^/]+))", "/api/v1/jobs/{id}/artifacts/{artifact}",
       "Download one artifact by id.",
       [this](const httplib::Request& req, httplib::Response& res) {
         const JobService::ArtifactFile f = jobs->Artifact(PathPart(req, 1), PathPart(req, 2));
         std::ifstream in(f.path, std::ios::binary);
         if (!in) throw ApiError::NotFound("artifact " + PathPart(req, 2) + ": its file is gone");
         res.set_header("Content-Disposition", "attachment; filename=\"" + f.name + "\"");
         res.set_content(ReadWholeFile(f.path), f.content_type.c_str());
       }},
  };
  routes.insert(routes.end(), added.begin(), added.end());
}

}  // namespace lakewatch
