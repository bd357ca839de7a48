#include "http/api_server.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/api_error.h"
#include "common/identifier.h"
#include "common/policy_cache.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "http/frame_cache.h"
#include "http/ws_hub.h"
#include "jobs/job_service.h"
#include "missions/mission_service.h"
#include "render/episode_frame.h"
#include "render/image.h"
#include "rl/policy_library.h"
#include "store/database.h"

// Last: <httplib.h> pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

#ifndef LAKEWATCH_VERSION
#define LAKEWATCH_VERSION "dev"
#endif

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

bool ConstantTimeEquals(const std::string& a, const std::string& b) {
  // Every byte of the longer string is looked at whatever the contents.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

namespace {

struct Route {
  std::string method;   // GET, POST, DELETE
  std::string pattern;  // httplib regex
  std::string openapi;  // the path as OpenAPI writes it
  std::string summary;
  std::function<void(const httplib::Request&, httplib::Response&)> handler;
  // The success codes this route answers, as the OpenAPI document gives them; the
  // route wrapper turns any other 2xx into a 500, so the document cannot drift.
  std::vector<int> success = {200};
};

// Strings from clients may hold invalid UTF-8 (echoed in messages): replaced, not thrown.
std::string Dump(const json& body) {
  return body.dump(-1, ' ', false, json::error_handler_t::replace);
}

void SendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_content(Dump(body), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, int retry_after = 0) {
  res.status = status;
  if (retry_after > 0) res.set_header("Retry-After", std::to_string(retry_after));
  if (status == 401) res.set_header("WWW-Authenticate", "Bearer");
  res.set_content(Dump(json{{"error_code", code}, {"message", message}}), "application/json");
}

json ParseBody(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  Result<json> body = ParseJson(req.body, "body");
  if (!body.ok()) throw ApiError(400, "invalid_json", body.message());
  return body.take();
}

int IntParam(const httplib::Request& req, const std::string& name, int fallback, int lo, int hi) {
  if (!req.has_param(name.c_str())) return fallback;
  const std::string v = req.get_param_value(name.c_str());
  if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos)
    throw ApiError::InvalidParameter(name + ": expected an integer in [" + std::to_string(lo) +
                                     ", " + std::to_string(hi) + "]");
  const int n = std::stoi(v);
  if (n < lo || n > hi)
    throw ApiError::InvalidParameter(name + ": " + v + " is outside [" + std::to_string(lo) + ", " +
                                     std::to_string(hi) + "]");
  return n;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

struct ApiServer::Impl : Publisher {
  ServerOptions options;
  std::unique_ptr<Database> db;
  WsHub hub;
  std::unique_ptr<PolicyCache> policies;
  std::unique_ptr<MissionService> missions;
  std::unique_ptr<JobService> jobs;
  httplib::Server http;
  std::thread http_thread;
  std::vector<Route> routes;
  std::string maps_json;  // the cached answer of GET /api/v1/maps
  std::map<std::string, std::string> map_json;
  std::vector<GridMap> builtin_maps;  // which maps a policy fits is asked of these
  std::unique_ptr<FrameCache> frames;
  int port = 0;
  std::atomic<bool> stopped{false};

  void Publish(const std::string& topic, const std::string& payload) override {
    hub.Publish(topic, payload);
  }

  // Host must name this server (DNS-rebinding defence); anything goes on a non-loopback
  // bind, where the token guards every change.
  bool HostAllowed(const std::string& host, int for_port) const {
    if (!IsLoopback(options.host)) return true;
    const std::string p = ":" + std::to_string(for_port);
    for (const char* name : {"127.0.0.1", "localhost", "[::1]"})
      if (host == std::string(name) + p) return true;
    return host == options.host + p;
  }
  // A browser's Origin, when sent, must be the page this server served.
  bool OriginAllowed(const std::string& origin) const {
    if (origin.empty()) return true;
    const std::string prefix = "http://";
    if (origin.rfind(prefix, 0) != 0) return false;
    return HostAllowed(origin.substr(prefix.size()), port);
  }
  bool TokenAccepted(const std::string& authorization) const {
    if (options.token.empty()) return true;
    const std::string prefix = "Bearer ";
    if (authorization.rfind(prefix, 0) != 0) return false;
    return ConstantTimeEquals(authorization.substr(prefix.size()), options.token);
  }

  void AddRoutes();
  json OpenApi() const;
};

ApiServer::ApiServer() : impl_(std::make_unique<Impl>()) {}

ApiServer::~ApiServer() { Stop(); }

int ApiServer::port() const { return impl_->port; }
int ApiServer::ws_port() const { return impl_->hub.port(); }

void ApiServer::Wait() {
  if (impl_->http_thread.joinable()) impl_->http_thread.join();
}

void ApiServer::Stop() {
  Impl& m = *impl_;
  if (m.stopped.exchange(true)) return;
  m.http.stop();
  if (m.http_thread.joinable()) m.http_thread.join();
  m.hub.Stop();
  m.jobs.reset();
  m.missions.reset();
}

void ApiServer::Impl::AddRoutes() {
  auto id_of = [](const httplib::Request& req, int k) { return req.matches[k].str(); };
  routes = {
      {"GET", "/healthz", "/healthz", "Liveness: the server answers.",
       [](const httplib::Request&, httplib::Response& res) {
         SendJson(res, {{"status", "ok"}});
       }},
      {"GET", "/api/v1/version", "/api/v1/version",
       "The server's version, API level and WebSocket port.",
       [this](const httplib::Request&, httplib::Response& res) {
         SendJson(res, {{"name", "lakewatch"},
                        {"version", LAKEWATCH_VERSION},
                        {"api", "v1"},
                        {"websocket_port", hub.port()},
                        {"token_required", !options.token.empty()}});
       }},
      {"GET", "/api/v1/openapi.json", "/api/v1/openapi.json", "This API, described (OpenAPI 3).",
       [this](const httplib::Request&, httplib::Response& res) { SendJson(res, OpenApi()); }},
      {"GET", "/api/v1/maps", "/api/v1/maps", "The built-in maps.",
       [this](const httplib::Request&, httplib::Response& res) {
         res.set_content(maps_json, "application/json");
       }},
      {"GET", R"(/api/v1/maps/([^/]+))", "/api/v1/maps/{name}",
       "One map with its grid, deployment cells and georeference.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         auto it = map_json.find(id_of(req, 1));
         if (it == map_json.end()) throw ApiError::NotFound("no map \"" + id_of(req, 1) + "\"");
         res.set_content(it->second, "application/json");
       }},
      {"GET", "/api/v1/policies", "/api/v1/policies",
       "The trained networks: bundled ones and those of finished train jobs.",
       [this](const httplib::Request&, httplib::Response& res) {
         // What each network takes, and the built-in maps it can plan on ("any map" for a
         // map-agnostic one, which also plans on uploaded field maps).
         auto describe = [this](json& item, const std::string& path) {
           Result<PolicyHeader> h = ReadPolicyHeader(path);
           if (!h.ok()) return;
           item["network"] = {{"architecture", h.value().architecture},
                              {"map_agnostic", h.value().map_agnostic},
                              {"input", h.value().input}};
           json fits = json::array();
           for (const GridMap& m : builtin_maps)
             if (PolicyFitsMap(h.value(), path, m).ok()) fits.push_back(m.name());
           item["maps"] = fits;
         };
         json items = json::array();
         for (const PolicyInfo& p : ListPolicies()) {
           json item = {
               {"name", p.name}, {"source", "bundled"}, {"default", p.name == kBundledPolicy}};
           Result<json> config = ReadJsonFile(p.folder + "/config.json", "config");
           if (config.ok()) item["config"] = config.value();
           item["eval_csv"] = ReadFile(p.folder + "/eval.csv");
           describe(item, p.policy_path);
           items.push_back(item);
         }
         for (json& p : jobs->TrainedPolicies()) {
           p["default"] = false;
           describe(p, policies->PathOf(p["name"].get<std::string>()));
           items.push_back(p);
         }
         SendJson(res, {{"items", items}});
       }},
      {"POST",
       "/api/v1/missions",
       "/api/v1/missions",
       "Create a mission: map, planner, sds, seed, episode, policy, epsilon, config overrides, "
       "submission_id.",
       [this](const httplib::Request& req, httplib::Response& res) {
         bool created = false;
         const json m = missions->Create(ParseBody(req), &created);
         SendJson(res, m, created ? 201 : 200);
       },
       {201, 200}},
      {"GET", "/api/v1/missions", "/api/v1/missions", "List missions (limit, page_token).",
       [this](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->List(ParseLimit(req.get_param_value("limit")),
                                      req.get_param_value("page_token")));
       }},
      {"GET", R"(/api/v1/missions/([^/]+))", "/api/v1/missions/{id}",
       "A mission's state: agents, current step, metrics.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->State(id_of(req, 1)));
       }},
      {"DELETE",
       R"(/api/v1/missions/([^/]+))",
       "/api/v1/missions/{id}",
       "Delete a mission (409 while it runs).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         missions->Delete(id_of(req, 1));
         res.status = 204;
       },
       {204}},
      {"POST", R"(/api/v1/missions/([^/]+)/step)", "/api/v1/missions/{id}/step",
       "Advance the mission one fleet step; returns the step.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->Step(id_of(req, 1)));
       }},
      {"POST",
       R"(/api/v1/missions/([^/]+)/run)",
       "/api/v1/missions/{id}/run",
       "Run the mission to its end in the background (202); step_delay_ms paces it.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const json body = ParseBody(req);
         int delay = 0;
         if (body.contains("step_delay_ms")) {
           if (!body["step_delay_ms"].is_number_integer())
             throw ApiError::InvalidParameter("step_delay_ms: expected an integer");
           delay = body["step_delay_ms"].get<int>();
         }
         SendJson(res, missions->Run(id_of(req, 1), delay), 202);
       },
       {202}},
      {"POST",
       R"(/api/v1/missions/([^/]+)/stop)",
       "/api/v1/missions/{id}/stop",
       "Stop a running mission after the step in progress (202; 409 when it is not running); "
       "it keeps its steps and may run again.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->Stop(id_of(req, 1)), 202);
       },
       {202}},
      {"GET", R"(/api/v1/missions/([^/]+)/steps)", "/api/v1/missions/{id}/steps",
       "Per-step records (positions, actions, readings, rewards, metrics); from, to.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const int from = IntParam(req, "from", 0, 0, 100000);
         const int to = IntParam(req, "to", 100000, 0, 100000);
         SendJson(res, {{"items", missions->Steps(id_of(req, 1), from, to)}});
       }},
      {"GET",
       R"(/api/v1/missions/([^/]+)/frames/([0-9]{1,6})/([a-z,+]{1,40})\.png)",
       "/api/v1/missions/{id}/frames/{step}/{layer}.png",
       "A rendered layer at a step (truth, mean, uncertainty, knowledge, redundancy, "
       "trajectories, or L+trajectories); size=WxH.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         std::shared_ptr<Mission> m = missions->Get(id_of(req, 1));
         int width = 380, height = 580;
         if (req.has_param("size")) {
           const std::string size = req.get_param_value("size");
           // Exactly WxH: one 'x' between two runs of at most 4 digits ("64x64x64" is refused).
           const size_t x = size.find('x');
           const bool shaped = x != std::string::npos && x > 0 && x <= 4 &&
                               size.size() - x - 1 >= 1 && size.size() - x - 1 <= 4 &&
                               size.find_first_not_of("0123456789x") == std::string::npos &&
                               size.find('x', x + 1) == std::string::npos;
           if (!shaped || std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 64 ||
               height < 64 || width > 4096 || height > 4096)
             throw ApiError::InvalidParameter("size: expected WxH, each in [64, 4096]");
         }
         std::string layer = id_of(req, 3);
         for (char& c : layer)
           if (c == '+') c = ',';
         const Result<FrameRequest> request = ParseFrameRequest(layer);
         if (!request.ok()) throw ApiError::InvalidParameter("layer: " + request.message());
         if (m->spec().field() && request.value().layer == FrameLayer::kTruth)
           throw ApiError::InvalidParameter("layer: a field mission has no ground truth");
         const int t = std::stoi(id_of(req, 2));
         // A step that can no longer change is the same image for good: an ETag that the
         // browser may keep, and a copy in memory for the next asker.
         const std::optional<std::string> recorded = m->FrameVersion(t);
         if (!recorded)
           throw ApiError::NotFound("step " + std::to_string(t) + " is outside [0, " +
                                    std::to_string(m->State()["t"].get<int>()) + "]");
         const std::string& version = *recorded;
         const std::string key = std::string(LAKEWATCH_VERSION) + "/" + m->id() + "/" +
                                 std::to_string(t) + "/" + layer + "/" + std::to_string(width) +
                                 "x" + std::to_string(height) + "/" + version;
         char etag[24];
         std::snprintf(etag, sizeof etag, "\"%016zx\"", std::hash<std::string>()(key));
         res.set_header("ETag", etag);
         res.set_header("Cache-Control",
                        version.empty() ? "public, max-age=31536000, immutable" : "no-cache");
         if (req.get_header_value("If-None-Match") == etag) {
           res.status = 304;
           return;
         }
         std::shared_ptr<const std::string> png = frames->Get(key);
         if (!png) {
           Result<EpisodeFrame> frame = m->Frame(t, request.value());
           if (!frame.ok() && frame.status().code() == StatusCode::kNotFound)
             throw ApiError::NotFound(frame.message());
           if (!frame.ok()) throw ApiError::InvalidParameter("layer: " + frame.message());
           Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
           if (!context.ok()) throw ApiError(503, "renderer_unavailable", context.message(), 5);
           Result<Image> image = RenderFrame(*context.value(), frame.value().snapshot,
                                             frame.value().text, width, height);
           if (!image.ok()) throw ApiError(500, "internal", image.message());
           Result<std::string> encoded = EncodePng(image.value());
           if (!encoded.ok()) throw ApiError(500, "internal", encoded.message());
           png = std::make_shared<const std::string>(encoded.take());
           frames->Put(key, png);
         }
         res.set_content(*png, "image/png");
       },
       {200, 304}},
      {"GET", R"(/api/v1/missions/([^/]+)/trajectories\.geojson)",
       "/api/v1/missions/{id}/trajectories.geojson",
       "The vehicles' paths so far as GeoJSON LineStrings (lon/lat).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         Result<json> g = missions->Get(id_of(req, 1))->TrajectoriesGeoJson();
         if (!g.ok()) throw ApiError::Conflict(g.message());
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + id_of(req, 1) + ".geojson\"");
         res.set_content(g.value().dump(), "application/geo+json");
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/plan)", "/api/v1/missions/{id}/plan",
       "One vehicle's waypoints as a QGroundControl .plan (vehicle=K; a field mission: its "
       "next waypoint).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const int vehicle = IntParam(req, "vehicle", 0, 0, kMaxAgents - 1);
         const json plan = missions->VehiclePlan(id_of(req, 1), vehicle);
         res.set_header("Content-Disposition", "attachment; filename=\"" + id_of(req, 1) +
                                                   "-vehicle" + std::to_string(vehicle) +
                                                   ".plan\"");
         res.set_content(plan.dump(1), "application/json");
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/map\.geojson)", "/api/v1/missions/{id}/map.geojson",
       "The map at a step (step=K, default the last) as GeoJSON cells with the GP's mean and "
       "std.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const int step = IntParam(req, "step", -1, 0, 100000);
         Result<json> g = missions->Get(id_of(req, 1))->MapCellsGeoJson(step);
         if (!g.ok()) throw ApiError::Conflict(g.message());
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + id_of(req, 1) + "-map.geojson\"");
         res.set_content(g.value().dump(), "application/geo+json");
       }},
      {"POST", R"(/api/v1/missions/([^/]+)/readings)", "/api/v1/missions/{id}/readings",
       "Field mode: a batch of readings {\"readings\": [{vehicle, lon, lat | cell, value, "
       "time}]} or NDJSON (one per line); each item accepted, duplicate or refused with a "
       "reason.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const std::string type = req.get_header_value("Content-Type");
         const bool ndjson =
             type.rfind("application/x-ndjson", 0) == 0 || type.rfind("application/jsonl", 0) == 0;
         SendJson(res, missions->AddReadings(id_of(req, 1), req.body, ndjson));
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/readings\.csv)", "/api/v1/missions/{id}/readings.csv",
       "Field mode: every accepted reading as CSV.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const std::string csv = missions->ReadingsCsv(id_of(req, 1));
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + id_of(req, 1) + "-readings.csv\"");
         res.set_content(csv, "text/csv");
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/next)", "/api/v1/missions/{id}/next",
       "Field mode: each active vehicle's next waypoint (cell, lon/lat) and budget left.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->Next(id_of(req, 1)));
       }},
      {"POST", R"(/api/v1/missions/([^/]+)/vehicles/([^/]+)/retire)",
       "/api/v1/missions/{id}/vehicles/{name}/retire",
       "Field mode: take a vehicle out of the mission (the plan no longer counts on it).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, missions->Retire(id_of(req, 1), id_of(req, 2)));
       }},
      {"POST",
       "/api/v1/jobs",
       "/api/v1/jobs",
       "Submit a job: {\"type\": \"train\" | \"evaluate\", \"spec\": {...}, \"submission_id\"}.",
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
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Get(id_of(req, 1)));
       }},
      {"DELETE",
       R"(/api/v1/jobs/([^/]+))",
       "/api/v1/jobs/{id}",
       "Delete a finished job and its files (409 unless SUCCEEDED, FAILED or STOPPED).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         jobs->Delete(id_of(req, 1));
         res.status = 204;
       },
       {204}},
      {"POST",
       R"(/api/v1/jobs/([^/]+)/stop)",
       "/api/v1/jobs/{id}/stop",
       "Ask a job to stop (202, best effort; 409 when already finished).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Stop(id_of(req, 1)), 202);
       },
       {202}},
      {"GET", R"(/api/v1/jobs/([^/]+)/logs)", "/api/v1/jobs/{id}/logs",
       "The job's log lines (limit, page_token).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Events(id_of(req, 1), "log",
                                    ParsePageToken(req.get_param_value("page_token")),
                                    ParseLimit(req.get_param_value("limit"))));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/metrics)", "/api/v1/jobs/{id}/metrics",
       "The job's live metrics (training episodes and evaluations; limit, page_token).",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Events(id_of(req, 1), "metric",
                                    ParsePageToken(req.get_param_value("page_token")),
                                    ParseLimit(req.get_param_value("limit"))));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts)", "/api/v1/jobs/{id}/artifacts",
       "The job's files: CSV, JSON, policies, checkpoints.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         SendJson(res, jobs->Artifacts(id_of(req, 1)));
       }},
      {"GET", R"(/api/v1/jobs/([^/]+)/artifacts/([^/]+))", "/api/v1/jobs/{id}/artifacts/{artifact}",
       "Download one artifact by id.",
       [this, id_of](const httplib::Request& req, httplib::Response& res) {
         const JobService::ArtifactFile f = jobs->Artifact(id_of(req, 1), id_of(req, 2));
         std::ifstream in(f.path, std::ios::binary);
         if (!in) throw ApiError::NotFound("artifact " + id_of(req, 2) + ": its file is gone");
         res.set_header("Content-Disposition", "attachment; filename=\"" + f.name + "\"");
         res.set_content(ReadFile(f.path), f.content_type.c_str());
       }},
  };
}

json ApiServer::Impl::OpenApi() const {
  json paths = json::object();
  for (const Route& r : routes) {
    std::string method = r.method;
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    json responses = {
        {"default", {{"description", "an error: {\"error_code\": ..., \"message\": ...}"}}}};
    for (const int code : r.success)
      responses[std::to_string(code)] = {{"description", code == 201   ? "created"
                                                         : code == 202 ? "accepted"
                                                         : code == 204 ? "done, no content"
                                                                       : "success"}};
    json op = {{"summary", r.summary}, {"responses", responses}};
    json parameters = json::array();
    for (size_t at = r.openapi.find('{'); at != std::string::npos;
         at = r.openapi.find('{', at + 1)) {
      const std::string name = r.openapi.substr(at + 1, r.openapi.find('}', at) - at - 1);
      parameters.push_back(
          {{"name", name}, {"in", "path"}, {"required", true}, {"schema", {{"type", "string"}}}});
    }
    if (!parameters.empty()) op["parameters"] = parameters;
    if (r.method != "GET") op["security"] = json::array({{{"bearer", json::array()}}});
    paths[r.openapi][method] = op;
  }
  return {
      {"openapi", "3.0.3"},
      {"info",
       {{"title", "Lakewatch"},
        {"version", LAKEWATCH_VERSION},
        {"description",
         "Missions, training and evaluation jobs for fleets of ASVs mapping water "
         "contamination. WebSocket streams on the ws port: /missions/{id}, /jobs/{id}."}}},
      {"components", {{"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}}}},
      {"paths", paths}};
}

Result<std::unique_ptr<ApiServer>> ApiServer::Start(const ServerOptions& options) {
  if (!IsLoopback(options.host) && options.token.empty())
    return Status::Error("serve: refusing to listen on " + options.host +
                         " without a token: give --token-file FILE (or bind 127.0.0.1)");
  std::unique_ptr<ApiServer> server(new ApiServer());
  Impl& m = *server->impl_;
  m.options = options;
  std::error_code ec;
  fs::create_directories(options.data_dir + "/jobs", ec);
  if (ec) return Status::Error(options.data_dir + ": cannot create: " + ec.message());
  Result<std::unique_ptr<Database>> db = Database::Open(options.data_dir + "/lakewatch.db");
  if (!db.ok()) return db.status();
  m.db = db.take();

  // The maps answer from memory: they do not change while the server runs.
  json map_list = json::array();
  for (const std::string& name : BuiltinMapNames()) {
    Result<GridMap> map = LoadBuiltinMap(name);
    if (!map.ok()) return map.status();
    json full = MapToJson(map.value());
    m.map_json[name] = full.dump();
    m.builtin_maps.push_back(map.value());
    full.erase("grid");
    map_list.push_back(full);
  }
  m.maps_json = json{{"items", map_list}}.dump();

  m.policies = std::make_unique<PolicyCache>(options.data_dir + "/jobs");
  m.frames = std::make_unique<FrameCache>(options.frame_cache_bytes);
  MissionLimits mission_limits;
  mission_limits.max_running = options.max_running_missions;
  m.missions = std::make_unique<MissionService>(*m.db, m, *m.policies, mission_limits);
  Status st = m.missions->Init();
  if (!st.ok()) return st;
  JobLimits job_limits;
  job_limits.max_running = options.max_running_jobs;
  job_limits.max_queued = options.max_queued_jobs;
  m.jobs =
      std::make_unique<JobService>(*m.db, m, *m.policies, options.data_dir + "/jobs", job_limits);
  st = m.jobs->Init();
  if (!st.ok()) return st;

  // HTTP: bind first so that the WebSocket hub's Origin check knows the port.
  httplib::Server& http = m.http;
  http.set_tcp_nodelay(true);
  http.set_keep_alive_max_count(1000);
  http.set_payload_max_length(options.max_body_bytes);
  const int threads = options.http_threads;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  if (options.port == 0) {
    m.port = http.bind_to_any_port(options.host);
    if (m.port <= 0) return Status::Error("serve: cannot listen on " + options.host);
  } else {
    if (!http.bind_to_port(options.host, options.port))
      return Status::Error("serve: cannot listen on " + options.host + ":" +
                           std::to_string(options.port) + " (in use?)");
    m.port = options.port;
  }

  Impl* impl = &m;
  http.set_pre_routing_handler([impl](const httplib::Request& req, httplib::Response& res) {
    // The decoded path with a NUL or another control byte: a C-string lookup would cut it
    // (/index.html%00.js served index.html).
    for (const char c : req.path)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        SendError(res, 400, "bad_request", "the path holds a control character");
        return httplib::Server::HandlerResponse::Handled;
      }
    if (!impl->HostAllowed(req.get_header_value("Host"), impl->port)) {
      SendError(res, 403, "forbidden_host", "Host header does not name this server");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!impl->OriginAllowed(req.get_header_value("Origin"))) {
      SendError(res, 403, "forbidden_origin", "requests from other origins are refused");
      return httplib::Server::HandlerResponse::Handled;
    }
    const bool mutating = req.method != "GET" && req.method != "HEAD" && req.method != "OPTIONS";
    if (mutating && !impl->TokenAccepted(req.get_header_value("Authorization"))) {
      SendError(res, 401, "unauthorized", "this server needs Authorization: Bearer <token>");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  m.AddRoutes();
  for (const Route& r : m.routes) {
    auto handler = [h = r.handler, success = r.success](const httplib::Request& req,
                                                        httplib::Response& res) {
      try {
        h(req, res);
        const bool declared =
            std::find(success.begin(), success.end(), res.status) != success.end();
        if (res.status >= 200 && res.status < 300 && !declared)
          SendError(res, 500, "internal",
                    "the server answered " + std::to_string(res.status) +
                        ", which this route does not declare");
      } catch (const ApiError& e) {
        SendError(res, e.status, e.code, e.what(), e.retry_after);
      } catch (const json::exception& e) {
        SendError(res, 400, "invalid_parameter", e.what());
      }
    };
    if (r.method == "GET") http.Get(r.pattern, handler);
    if (r.method == "POST") http.Post(r.pattern, handler);
    if (r.method == "DELETE") http.Delete(r.pattern, handler);
  }
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        SendError(res, 500, "internal", "the server failed on this request");
      });
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [](const httplib::Request&, httplib::Response& res) -> httplib::Server::HandlerResponse {
        // Only fills what no handler answered: httplib's own 404, 413, 400.
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        switch (res.status) {
          case 404:
            SendError(res, 404, "not_found", "no such resource");
            break;
          case 413:
            SendError(res, 413, "payload_too_large", "the request body is over the size limit");
            break;
          case 405:
            SendError(res, 405, "method_not_allowed", "method not allowed here");
            break;
          case 400:
            SendError(res, 400, "bad_request",
                      "malformed HTTP request (a POST needs a Content-Length, even for no body)");
            break;
          default:
            SendError(res, res.status, res.status < 500 ? "bad_request" : "internal",
                      "the request could not be served");
        }
        return httplib::Server::HandlerResponse::Handled;
      }));
  if (!options.web_dir.empty() && fs::is_directory(options.web_dir))
    http.set_mount_point("/", options.web_dir);

  WsHubOptions ws;
  ws.host = options.host;
  ws.port = options.ws_port;
  ws.allowed = [impl](const std::string& host, const std::string& origin,
                      const std::string& authorization, const std::string& protocols) {
    if (!impl->HostAllowed(host, impl->hub.port()) || !impl->OriginAllowed(origin)) return false;
    if (impl->options.token.empty()) return true;
    if (impl->TokenAccepted(authorization)) return true;
    // Browsers cannot set headers on an upgrade: the subprotocol "bearer.<token>".
    std::stringstream list(protocols);
    for (std::string p; std::getline(list, p, ',');) {
      p.erase(0, p.find_first_not_of(' '));
      if (p.rfind("bearer.", 0) == 0 && ConstantTimeEquals(p.substr(7), impl->options.token))
        return true;
    }
    return false;
  };
  ws.exists = [impl](const std::string& topic) {
    try {
      if (topic.rfind("missions/", 0) == 0) return impl->missions->Exists(topic.substr(9));
      if (topic.rfind("jobs/", 0) == 0) return impl->jobs->Get(topic.substr(5)).is_object();
    } catch (const ApiError&) {
    }
    return false;
  };
  ws.on_subscribe = [impl](const std::string& topic,
                           const std::function<void(const std::string&)>& send,
                           const std::function<void()>& subscribe) {
    if (topic.rfind("missions/", 0) == 0) {
      impl->missions->WithBacklog(topic.substr(9), send, subscribe);
    } else {
      const json job = impl->jobs->Get(topic.substr(5));
      subscribe();
      send(json{{"type", "state"}, {"job", job["id"]}, {"state", job["state"]}, {"job_record", job}}
               .dump());
    }
  };
  st = m.hub.Start(ws);
  if (!st.ok()) return st;
  m.http_thread = std::thread([impl] { impl->http.listen_after_bind(); });
  return server;
}

}  // namespace lakewatch
