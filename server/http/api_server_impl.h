// The API server's inside, shared by the translation units that add its routes
// (api_server.cc: the server's own, mission_routes.cc, job_routes.cc). Not a public header.
#pragma once

#include <strings.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/policy_cache.h"
#include "http/api_server.h"
#include "http/frame_cache.h"
#include "http/render_budget.h"
#include "http/ws_hub.h"
#include "jobs/job_service.h"
#include "link/field_link.h"
#include "missions/mission_service.h"
#include "store/database.h"

// Last: <httplib.h> pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include "http/guarded_server.h"

#ifndef LAKEWATCH_VERSION
#define LAKEWATCH_VERSION "dev"
#endif

namespace lakewatch {

struct Route {
  std::string method;   // GET, POST, DELETE
  std::string pattern;  // httplib regex
  std::string openapi;  // the path as OpenAPI writes it
  std::string summary;
  // Answers the request, or returns the failure for the route wrapper to answer.
  std::function<Status(const httplib::Request&, httplib::Response&)> handler;
  // The success codes this route answers, as the OpenAPI document gives them; the
  // route wrapper turns any other 2xx into a 500, so the document cannot drift.
  std::vector<int> success = {200};
  // Its query parameters, (name, what it does), as the OpenAPI document gives them.
  std::vector<std::pair<std::string, std::string>> query = {};
};

// Strings from clients may hold invalid UTF-8 (echoed in messages): replaced, not thrown.
std::string DumpJson(const nlohmann::json& body);
void SendJson(httplib::Response& res, const nlohmann::json& body, int status = 200);
void SendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, int retry_after = 0);
// The one place a failure becomes an HTTP answer: its status code, error_code (the
// Status's reason, else the code's name), message and Retry-After.
void SendStatus(httplib::Response& res, const Status& failure);
// The request's JSON body ({} when empty); refused (reason invalid_json) otherwise.
Result<nlohmann::json> ParseBody(const httplib::Request& req);
// Query parameter `name` as an integer in [lo, hi], `fallback` when absent.
Result<int> IntParam(const httplib::Request& req, const std::string& name, int fallback, int lo,
                     int hi);
std::string ReadWholeFile(const std::string& path);
// A runs table's query string: limit, page_token, order, sort, dir, q, tag, archived,
// created_after, created_before and the filters of `columns`; any other parameter (but
// those in `others`, which the route reads itself) is refused by name.
Result<ListQuery> ReadListQuery(const httplib::Request& req, const ListingColumns& columns,
                                const std::vector<std::string>& others = {});
// Those parameters as the route table documents them.
std::vector<std::pair<std::string, std::string>> ListQueryParameters(const ListingColumns& columns);
// The value of the session cookie (kSessionCookie) in a Cookie header; "" when absent.
inline constexpr const char* kSessionCookie = "lakewatch_token";
std::string SessionCookieValue(const std::string& cookie_header);
// The k-th capture of the route's pattern (an id).
inline std::string PathPart(const httplib::Request& req, int k) { return req.matches[k].str(); }

struct ApiServer::Impl : Publisher {
  ServerOptions options;
  std::unique_ptr<Database> db;
  std::unique_ptr<WsHub> hub;  // plain or TLS, made first in Start
  std::unique_ptr<PolicyCache> policies;
  std::unique_ptr<MissionService> missions;
  std::unique_ptr<JobService> jobs;
  // Field missions driven over MAVLink, by mission id (after `missions`: stopped before it).
  // Each link's settings are kept in its folder (LinkFolder) until DELETE .../link, so that a
  // restart opens it again; one that could not be opened at start is kept with its reason.
  struct UnopenedLink {
    std::string reason;
    std::optional<LinkSettings> settings;  // none when the kept settings no longer read
  };
  std::mutex links_mutex;  // guards both maps
  std::map<std::string, std::unique_ptr<FieldLink>> links;
  std::map<std::string, UnopenedLink> unopened_links;
  std::unique_ptr<GuardedServer> http;  // HTTPS with a certificate
  std::thread http_thread;
  // glibc keeps what the missions' maps free in its per-thread arenas: a soak's RSS grew
  // 47% over five minutes, and malloc_trim gave 46% of it back. Trimmed every 30 s.
  std::thread trimmer;
  std::mutex trimmer_mutex;
  std::condition_variable trimmer_wake;
  std::vector<Route> routes;
  std::string maps_json;  // the cached answer of GET /api/v1/maps
  std::map<std::string, std::string> map_json;
  std::vector<GridMap> builtin_maps;  // which maps a policy fits is asked of these
  std::unique_ptr<FrameCache> frames;
  // 64 Mpx drawn at once (four 4096 x 4096 frames: their buffers about 0.5 GB).
  RenderBudget render_budget{int64_t{64} << 20};
  int port = 0;
  std::atomic<bool> stopped{false};

  void Publish(const std::string& topic, const std::string& payload) override {
    hub->Publish(topic, payload);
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
  // The origin the page was served from, as the browser saw it: this server's scheme and
  // the Host it was asked for, or under --trust-proxy the proxy's X-Forwarded-Proto/Host.
  std::string PageOrigin(const std::function<std::string(const std::string&)>& header) const {
    std::string scheme = options.tls_cert.empty() ? "http" : "https";
    std::string host = header("Host");
    if (options.trust_proxy) {
      if (const std::string p = header("X-Forwarded-Proto"); !p.empty()) scheme = p;
      if (const std::string h = header("X-Forwarded-Host"); !h.empty()) host = h;
    }
    return scheme + "://" + host;
  }
  // A browser's Origin, when sent, must be the page's: scheme, host and port.
  bool OriginAllowed(const std::function<std::string(const std::string&)>& header) const {
    const std::string origin = header("Origin");
    return origin.empty() || strcasecmp(origin.c_str(), PageOrigin(header).c_str()) == 0;
  }
  // An upgrade on the WebSocket port itself comes from a page of the HTTP port on the same
  // host name: its Origin is that page's (scheme, host name, the HTTP port). Through a
  // proxy's path (--trust-proxy), it is the proxy's page origin, as for HTTP.
  bool StreamOriginAllowed(const std::function<std::string(const std::string&)>& header) const {
    const std::string origin = header("Origin");
    if (origin.empty()) return true;
    if (options.trust_proxy && !header("X-Forwarded-Host").empty()) return OriginAllowed(header);
    const std::string host = header("Host");
    const std::string name = host.substr(0, host.rfind(':'));
    const std::string page = std::string(options.tls_cert.empty() ? "http" : "https") + "://" +
                             name + ":" + std::to_string(port);
    return strcasecmp(origin.c_str(), page.c_str()) == 0 &&
           HostAllowed(name + ":" + std::to_string(port), port);
  }
  bool TokenAccepted(const std::string& authorization) const {
    if (options.token.empty()) return true;
    // The scheme is case-insensitive (RFC 7235 §2.1): "bearer x" is "Bearer x".
    if (authorization.size() < 7 || strncasecmp(authorization.c_str(), "Bearer ", 7) != 0)
      return false;
    return ConstantTimeEquals(authorization.substr(7), options.token);
  }
  // The bearer header, or the session cookie the page's sign-in set (images and
  // downloads cannot send a header).
  bool RequestAuthorized(const httplib::Request& req) const {
    if (TokenAccepted(req.get_header_value("Authorization"))) return true;
    const std::string cookie = SessionCookieValue(req.get_header_value("Cookie"));
    return !cookie.empty() && ConstantTimeEquals(cookie, options.token);
  }

  // ApiServer::Start, in order.
  Status OpenStore();
  Status OpenCheckedDatabase(const std::string& path);
  Status LoadMaps();
  Status StartServices();
  Status BindHttp();
  void GuardRequests();
  void RegisterRoutes();
  void AnswerUnhandled();
  Status StartStreams();
  void ReopenLinks();
  Status StartListening();

  void AddRoutes();
  void AddServerRoutes();
  void AddMissionRoutes();
  void AddJobRoutes();
  void AddLinkRoutes();
  // Where mission `id`'s link keeps its settings (link.json) and each boat's .tlog.
  std::string LinkFolder(const std::string& id) const { return options.data_dir + "/links/" + id; }
  // A page of a job's events of one kind (log, metric).
  Status SendEvents(const httplib::Request& req, httplib::Response& res, const std::string& kind);
  nlohmann::json OpenApi() const;
};

}  // namespace lakewatch
