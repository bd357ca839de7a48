#include "http/api_server.h"

#include <malloc.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/policy_cache.h"
#include "core/json_file.h"
#include "core/map_json.h"
#include "core/map_library.h"
#include "http/frame_cache.h"
#include "http/ws_hub.h"
#include "jobs/job_service.h"
#include "missions/mission_service.h"
#include "render/episode_frame.h"
#include "render/image.h"
#include "rl/policy_library.h"
#include "store/database.h"
#include "store/schema.h"

// Last: it includes <httplib.h>, which pulls in <resolv.h>, whose `_res` macro breaks
// Eigen's headers.
#include "http/api_server_impl.h"
#include "http/connection_pool.h"

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

bool IsLoopback(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  // A dotted quad 127.a.b.c, each part 0..255 ("127.evil.example" is not one).
  int parts[4];
  char tail = 0;
  if (std::sscanf(host.c_str(), "%d.%d.%d.%d%c", &parts[0], &parts[1], &parts[2], &parts[3],
                  &tail) != 4 ||
      host.find_first_not_of("0123456789.") != std::string::npos)
    return false;
  for (int p : parts)
    if (p < 0 || p > 255) return false;
  return parts[0] == 127;
}

ApiServer::ApiServer() : impl_(std::make_unique<Impl>()) {}

ApiServer::~ApiServer() { Stop(); }

int ApiServer::port() const { return impl_->port; }
int ApiServer::ws_port() const { return impl_->hub ? impl_->hub->port() : 0; }

void ApiServer::Wait() {
  if (impl_->http_thread.joinable()) impl_->http_thread.join();
}

std::string ApiServer::ServeBytes(std::string_view request) {
  return impl_->http->ServeBytes(request);
}

void ApiServer::Stop() {
  Impl& m = *impl_;
  if (m.stopped.exchange(true)) return;
  if (m.http) m.http->stop();
  if (m.http_thread.joinable()) m.http_thread.join();
  {
    std::lock_guard<std::mutex> lock(m.trimmer_mutex);  // stopped is set: it wakes and ends
  }
  m.trimmer_wake.notify_all();
  if (m.trimmer.joinable()) m.trimmer.join();
  if (m.hub) m.hub->Stop();
  {
    std::lock_guard<std::mutex> lock(m.links_mutex);
    m.links.clear();  // their threads post into missions: stopped first
  }
  m.jobs.reset();
  m.missions.reset();
}

void ApiServer::Impl::AddRoutes() {
  routes.clear();
  AddServerRoutes();
  AddMissionRoutes();
  AddJobRoutes();
  AddLinkRoutes();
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
    for (const auto& [name, description] : r.query)
      parameters.push_back({{"name", name},
                            {"in", "query"},
                            {"required", false},
                            {"description", description},
                            {"schema", {{"type", "string"}}}});
    if (!parameters.empty()) op["parameters"] = parameters;
    const bool open = r.openapi == "/healthz" || r.openapi == "/api/v1/session" ||
                      (r.method == "GET" && options.public_read);
    if (!open && !options.token.empty())
      op["security"] = json::array({{{"bearer", json::array()}}});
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

// The data folder and its database, migrated to this version's schema.
Status ApiServer::Impl::OpenStore() {
  std::error_code ec;
  fs::create_directories(options.data_dir + "/jobs", ec);
  if (ec) return Status::IoError(options.data_dir + ": cannot create: " + ec.message());
  const std::string path = options.data_dir + "/lakewatch.db";
  Status checked = OpenCheckedDatabase(path);
  if (checked.ok() || !options.new_database || checked.reason() != "damaged_database")
    return checked;
  // --new-database: the damaged file is kept aside, whole, and a new one begun.
  db.reset();
  const std::string aside =
      path + ".damaged-" + std::to_string(static_cast<long long>(std::time(nullptr)));
  for (const char* suffix : {"", "-wal", "-shm"}) {
    if (!fs::exists(path + suffix)) continue;
    fs::rename(path + suffix, aside + suffix, ec);
    if (ec) return Status::IoError(path + suffix + ": cannot move aside: " + ec.message());
  }
  std::fprintf(stderr, "lakewatch serve: %s was damaged (%s); kept as %s, a new database begun\n",
               path.c_str(), checked.message().c_str(), aside.c_str());
  return OpenCheckedDatabase(path);
}

// Opens, checks (PRAGMA quick_check: the file's structure) and migrates the database, then
// checks that every table is there: a damaged one is refused in words (reason
// damaged_database), never served with a 5xx on every request.
Status ApiServer::Impl::OpenCheckedDatabase(const std::string& path) {
  const std::string fix =
      ": restore it from a backup, or start with --new-database to keep it aside and begin a new "
      "one";
  const bool existed = fs::exists(path);
  Result<std::unique_ptr<Database>> opened = Database::Open(path);
  // A file there that SQLite cannot open as a database is a damaged one.
  if (!opened.ok() && existed && opened.status().reason() == "storage_failed")
    return Status::IoError("database " + path + " is damaged (" + opened.message() + ")" + fix)
        .WithReason("damaged_database");
  if (!opened.ok()) return opened.status();
  db = opened.take();
  Result<std::vector<SqlRow>> check = db->Query("PRAGMA quick_check");
  if (!check.ok() || check.value().empty() || check.value()[0].Text(0) != "ok")
    return Status::IoError(
               "database " + path + " is damaged (quick_check: " +
               (check.ok() && !check.value().empty() ? check.value()[0].Text(0) : check.message()) +
               ")" + fix)
        .WithReason("damaged_database");
  LW_RETURN_IF_ERROR(MigrateSchema(*db));
  for (const char* table : {"missions", "mission_steps", "field_events", "field_readings", "jobs",
                            "job_events", "artifacts"}) {
    Result<std::vector<SqlRow>> found =
        db->Query("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1", {table});
    if (!found.ok()) return found.status().WithContext("database " + path);
    if (found.value().empty())
      return Status::IoError("database " + path + " has no table " + table + fix)
          .WithReason("damaged_database");
  }
  return Status::Ok();
}

// The built-in maps, answered from memory: they do not change while the server runs.
Status ApiServer::Impl::LoadMaps() {
  json map_list = json::array();
  for (const std::string& name : BuiltinMapNames()) {
    Result<GridMap> map = LoadBuiltinMap(name);
    if (!map.ok()) return map.status();
    json full = MapToJson(map.value());
    map_json[name] = full.dump();
    builtin_maps.push_back(map.value());
    full.erase("grid");
    map_list.push_back(full);
  }
  maps_json = json{{"items", map_list}}.dump();
  return Status::Ok();
}

// The policy and frame caches, then the missions and jobs, which recover what a restart left.
Status ApiServer::Impl::StartServices() {
  policies = std::make_unique<PolicyCache>(options.data_dir + "/jobs");
  frames = std::make_unique<FrameCache>(options.frame_cache_bytes);
  MissionLimits mission_limits;
  mission_limits.max_running = options.max_running_missions;
  mission_limits.max_idle_bytes = options.idle_mission_bytes;
  missions = std::make_unique<MissionService>(*db, *this, *policies, mission_limits);
  LW_RETURN_IF_ERROR(missions->Init());
  JobLimits job_limits;
  job_limits.max_running = options.max_running_jobs;
  job_limits.max_queued = options.max_queued_jobs;
  jobs = std::make_unique<JobService>(*db, *this, *policies, options.data_dir + "/jobs", job_limits,
                                      options.cluster);
  return jobs->Init();
}

// The HTTP server, its headers and limits, bound (not yet listening).
Status ApiServer::Impl::BindHttp() {
  // HTTP: bind first so that the WebSocket hub's Origin check knows the port.
  if (options.tls_cert.empty() != options.tls_key.empty())
    return Status::InvalidArgument("serve: --tls-cert and --tls-key go together");
  // A body's wire bytes may be twice the API's body cap (chunked framing), whatever it is.
  RequestLimits limits = options.request_limits;
  limits.max_body_wire_bytes =
      std::max(limits.max_body_wire_bytes, 2 * options.max_body_bytes + size_t{64} * 1024);
  http = std::make_unique<GuardedServer>(limits);
  httplib::Server& server = *http;
  if (!options.tls_cert.empty())
    LW_RETURN_IF_ERROR(http->UseTls(options.tls_cert, options.tls_key));
  // The page runs only its own scripts, in no one else's frame; answers are what they say.
  std::string tile_source;
  if (!options.tiles_url.empty()) {
    Result<std::string> origin = TileOrigin(options.tiles_url);
    if (!origin.ok()) return origin.status();
    tile_source = " " + origin.value();
  }
  server.set_default_headers(
      {{"X-Content-Type-Options", "nosniff"},
       {"X-Frame-Options", "DENY"},
       {"Content-Security-Policy",
        "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data: blob:" +
            tile_source + "; connect-src 'self' ws: wss:; frame-ancestors 'none'"}});
  server.set_tcp_nodelay(true);
  server.set_keep_alive_max_count(1000);
  server.set_payload_max_length(options.max_body_bytes);
  const size_t connections = static_cast<size_t>(options.max_connections);
  server.new_task_queue = [connections] { return new ConnectionPool(connections); };
  // httplib listens with a queue of 5: a burst of connections beyond it has SYNs dropped,
  // each retried a second later. The listening socket is noted as it is made and listened
  // on again, once bound, with a queue as deep as the connections served at once.
  auto listening = std::make_shared<int>(-1);
  server.set_socket_options([listening](socket_t sock) {
    httplib::default_socket_options(sock);
    *listening = sock;
  });
  if (options.port == 0) {
    port = server.bind_to_any_port(options.host);
    if (port <= 0) return Status::Unavailable("serve: cannot listen on " + options.host);
  } else {
    if (!server.bind_to_port(options.host, options.port))
      return Status::Unavailable("serve: cannot listen on " + options.host + ":" +
                                 std::to_string(options.port) + " (in use?)");
    port = options.port;
  }
  if (*listening >= 0) ::listen(*listening, static_cast<int>(connections));
  return Status::Ok();
}

// Every request checked before its route: framing, Host, Origin and the token.
void ApiServer::Impl::GuardRequests() {
  httplib::Server& server = *http;
  Impl* impl = this;
  server.set_pre_routing_handler([impl](const httplib::Request& req, httplib::Response& res) {
    // Gzip, never brotli: httplib compresses a brotli answer at quality 11 on every request
    // (0.58 s for Leaflet's 425 KB script on this machine, gzip 16 ms), which held the page's
    // first draw at about a second. The request is httplib's own, writable object.
    auto& headers = const_cast<httplib::Request&>(req).headers;
    for (auto h = headers.find("Accept-Encoding");
         h != headers.end() && h->first == "Accept-Encoding"; ++h) {
      std::string kept;
      std::stringstream list(h->second);
      for (std::string coding; std::getline(list, coding, ',');) {
        const size_t from = coding.find_first_not_of(' ');
        if (from == std::string::npos || coding.compare(from, 2, "br") == 0) continue;
        kept += (kept.empty() ? "" : ", ") + coding.substr(from);
      }
      h->second = kept;
    }
    // One byte range at most: a list of ranges ("0-,0-,...") would make any answer that many
    // times its size (RFC 9110 §14.2 lets a server ignore Range: the whole answer is sent).
    if (req.get_header_value("Range").find(',') != std::string::npos) {
      headers.erase("Range");
      const_cast<httplib::Request&>(req).ranges.clear();  // httplib parsed them already
    }
    // The decoded path with a NUL or another control byte: a C-string lookup would cut it
    // (/index.html%00.js served index.html).
    for (const char c : req.path)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        SendError(res, 400, "bad_request", "the path holds a control character");
        return httplib::Server::HandlerResponse::Handled;
      }
    // One framing of every request (RFC 9112 §6.3): both framings at once, a repeated
    // Content-Length or a list in one ("2, 40"), or a body on a method that has none (its
    // bytes would be read as the next request, past a proxy that saw one) are refused, and
    // the connection is closed after the answer: what follows is not trusted to be a request.
    auto refuse_framing = [&res](const std::string& why) {
      res.set_header("Connection", "close");
      SendError(res, 400, "bad_request", why);
      GuardedServer::CloseAfterThisAnswer();
      return httplib::Server::HandlerResponse::Handled;
    };
    if (req.has_header("Content-Length") && req.has_header("Transfer-Encoding"))
      return refuse_framing(
          "a request carries either Content-Length or Transfer-Encoding, not both");
    const std::string length = req.get_header_value("Content-Length");
    if (req.get_header_value_count("Content-Length") > 1 ||
        (req.has_header("Content-Length") &&
         (length.empty() || length.find_first_not_of("0123456789") != std::string::npos)))
      return refuse_framing("Content-Length: one decimal number, given once");
    const bool has_body =
        (req.has_header("Content-Length") && length.find_first_not_of('0') != std::string::npos) ||
        req.has_header("Transfer-Encoding");
    static const std::set<std::string> kWithBodies = {"POST", "PUT", "PATCH", "DELETE"};
    if (has_body && !kWithBodies.count(req.method))
      return refuse_framing("a " + req.method + " request carries no body");
    if (!impl->HostAllowed(req.get_header_value("Host"), impl->port)) {
      res.set_header("Connection", "close");
      SendError(res, 403, "forbidden_host", "Host header does not name this server");
      GuardedServer::CloseAfterThisAnswer();
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!impl->OriginAllowed(
            [&req](const std::string& name) { return req.get_header_value(name); })) {
      SendError(res, 403, "forbidden_origin", "requests from other origins are refused");
      return httplib::Server::HandlerResponse::Handled;
    }
    // With a token, every API route needs it, reads included, unless --public-read opens
    // the reads; /healthz and the static page are open, and signing in checks its own.
    const bool api = req.path.rfind("/api/", 0) == 0;
    const bool read = req.method == "GET" || req.method == "HEAD";
    const bool open = !api || req.path == "/api/v1/session" || (read && impl->options.public_read);
    if (!open && !impl->RequestAuthorized(req)) {
      SendError(res, 401, "unauthorized",
                "this server needs its token: sign in on the page, or send Authorization: "
                "Bearer <token>");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
}

// The route table, each route wrapped: its Status answered, its success codes held, a POST's
// body read under the cap.
void ApiServer::Impl::RegisterRoutes() {
  httplib::Server& server = *http;
  AddRoutes();
  for (const Route& r : routes) {
    auto handler = [h = r.handler, success = r.success](const httplib::Request& req,
                                                        httplib::Response& res) {
      try {
        if (const Status failed = h(req, res); !failed.ok()) {
          SendStatus(res, failed);
          return;
        }
        const bool declared =
            std::find(success.begin(), success.end(), res.status) != success.end();
        if (res.status >= 200 && res.status < 300 && !declared)
          SendError(res, 500, "internal",
                    "the server answered " + std::to_string(res.status) +
                        ", which this route does not declare");
      } catch (const json::exception& e) {
        SendError(res, 400, "invalid_parameter", e.what());
      }
    };
    if (r.method == "GET") server.Get(r.pattern, handler);
    // A body is read through a counter so that the cap holds for chunked bodies too
    // (httplib caps only a declared Content-Length), as they arrive.
    auto read_body = [handler, cap = options.max_body_bytes](const httplib::Request& req,
                                                             httplib::Response& res,
                                                             const httplib::ContentReader& read) {
      // A request with neither Content-Length nor Transfer-Encoding has no body (RFC 9112
      // §6.3), as `curl -XPOST URL` sends: answered now, never read to the connection's end.
      if (!req.has_header("Content-Length") && !req.has_header("Transfer-Encoding")) {
        handler(req, res);
        return;
      }
      std::string body;
      bool over = false;
      const bool whole = read([&](const char* data, size_t n) {
        if (body.size() + n > cap) return !(over = true);
        body.append(data, n);
        return true;
      });
      // httplib refuses a declared Content-Length over the cap before the reader runs.
      if (!whole && !over) {
        const size_t declared =
            std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10);
        if (declared <= cap) {
          SendError(res, 400, "bad_request", "the request body could not be read whole");
          return;
        }
        over = true;
      }
      if (over) {
        SendError(res, 413, "payload_too_large",
                  "the request body is over the limit of " + std::to_string(cap) + " bytes");
        return;
      }
      // A copy that holds the body; its matches still point into req.path, which
      // outlives the call.
      httplib::Request with_body = req;
      with_body.body = std::move(body);
      handler(with_body, res);
    };
    if (r.method == "POST") server.Post(r.pattern, read_body);
    if (r.method == "PATCH") server.Patch(r.pattern, read_body);
    if (r.method == "DELETE") server.Delete(r.pattern, handler);
  }
}

// What no route answered (httplib's own errors, exceptions), and the static page.
void ApiServer::Impl::AnswerUnhandled() {
  httplib::Server& server = *http;
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        SendError(res, 500, "internal", "the server failed on this request");
      });
  server.set_error_handler(httplib::Server::HandlerWithResponse(
      [](const httplib::Request& req, httplib::Response& res) -> httplib::Server::HandlerResponse {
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
            GuardedServer::CloseAfterThisAnswer();
            break;
          case 400: {
            // httplib answers 400 to a method it does not know: that is a 405.
            static const std::set<std::string> kMethods = {
                "GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH"};
            if (!req.method.empty() && !kMethods.count(req.method)) {
              SendError(res, 405, "method_not_allowed", "method " + req.method + " is not served");
              GuardedServer::CloseAfterThisAnswer();
              break;
            }
            GuardedServer::CloseAfterThisAnswer();  // a request that did not parse
            SendError(res, 400, "bad_request",
                      "malformed HTTP request (a POST needs a Content-Length, even for no body)");
            break;
          }
          default:
            SendError(res, res.status, res.status < 500 ? "bad_request" : "internal",
                      "the request could not be served");
        }
        return httplib::Server::HandlerResponse::Handled;
      }));
  if (!options.web_dir.empty() && fs::is_directory(options.web_dir))
    server.set_mount_point("/", options.web_dir);
}

// The WebSocket hub: who may subscribe, to what, and what a subscriber gets first.
Status ApiServer::Impl::StartStreams() {
  Impl* impl = this;
  WsHubOptions ws;
  ws.host = options.host;
  ws.port = options.ws_port;
  ws.tls_cert = options.tls_cert;
  ws.tls_key = options.tls_key;
  ws.allowed = [impl](const std::function<std::string(const std::string&)>& header) {
    if (!impl->HostAllowed(header("Host"), impl->hub->port()) || !impl->StreamOriginAllowed(header))
      return false;
    if (impl->options.token.empty() || impl->options.public_read) return true;
    if (impl->TokenAccepted(header("Authorization"))) return true;
    // Browsers cannot set headers on an upgrade: the subprotocol "bearer.<token>".
    std::stringstream list(header("Sec-WebSocket-Protocol"));
    for (std::string p; std::getline(list, p, ',');) {
      p.erase(0, p.find_first_not_of(' '));
      if (p.rfind("bearer.", 0) == 0 && ConstantTimeEquals(p.substr(7), impl->options.token))
        return true;
    }
    return false;
  };
  ws.exists = [impl](const std::string& topic) {
    if (topic.rfind("missions/", 0) == 0) return impl->missions->Exists(topic.substr(9));
    if (topic.rfind("jobs/", 0) == 0) return impl->jobs->Get(topic.substr(5)).ok();
    return false;
  };
  ws.on_subscribe = [impl](const std::string& topic, const std::string& query,
                           const std::function<void(const std::string&)>& send,
                           const std::function<void()>& subscribe) -> Status {
    if (topic.rfind("missions/", 0) == 0) {
      // ?from=K resumes a stream that was cut: the backlog from step K on.
      int from = 0;
      if (!query.empty()) {
        const bool digits = query.rfind("from=", 0) == 0 && query.size() > 5 &&
                            query.size() <= 11 &&
                            query.find_first_not_of("0123456789", 5) == std::string::npos;
        if (!digits)
          return Status::InvalidArgument("query: expected from=K, K a step (0 to 999999)");
        from = std::stoi(query.substr(5));
      }
      return impl->missions->WithBacklog(topic.substr(9), from, send, subscribe);
    }
    Result<JobView> job = impl->jobs->Get(topic.substr(5));
    if (!job.ok()) return job.status();
    subscribe();
    send(JobStateMessage(job.value().id, job.value().state, "", &job.value()));
    return Status::Ok();
  };
  return hub->Start(ws);
}

// Serving on its own thread, and the allocator trimmed every 30 s.
Status ApiServer::Impl::StartListening() {
  Impl* impl = this;
  http_thread = std::thread([impl] { impl->http->listen_after_bind(); });
  trimmer = std::thread([impl] {
    std::unique_lock<std::mutex> lock(impl->trimmer_mutex);
    while (!impl->trimmer_wake.wait_for(lock, std::chrono::seconds(30),
                                        [impl] { return impl->stopped.load(); }))
      malloc_trim(0);
  });
  // httplib's stop() does nothing until the accept loop has begun: a server stopped sooner
  // would accept for ever. Started means listening.
  for (int k = 0; !http->is_running(); ++k) {
    if (k == 5000) return Status::Unavailable("serve: the HTTP server did not start listening");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return Status::Ok();
}

Result<std::unique_ptr<ApiServer>> ApiServer::Start(const ServerOptions& options) {
  if (!IsLoopback(options.host) && options.token.empty())
    return Status::InvalidArgument("serve: refusing to listen on " + options.host +
                                   " without a token: give --token-file FILE (or bind 127.0.0.1)");
  std::unique_ptr<ApiServer> server(new ApiServer());
  Impl& m = *server->impl_;
  m.options = options;
  // Before the services, which publish from their first moment (a recovered job may start
  // at once); it listens only once Start below has been called.
  m.hub = std::make_unique<WsHub>(!options.tls_cert.empty());
  LW_RETURN_IF_ERROR(m.OpenStore());
  LW_RETURN_IF_ERROR(m.LoadMaps());
  LW_RETURN_IF_ERROR(m.StartServices());
  LW_RETURN_IF_ERROR(m.BindHttp());
  m.GuardRequests();
  m.RegisterRoutes();
  m.AnswerUnhandled();
  LW_RETURN_IF_ERROR(m.StartStreams());
  m.ReopenLinks();
  LW_RETURN_IF_ERROR(m.StartListening());
  return server;
}

}  // namespace lakewatch
