// `lakewatch serve`: the REST API (cpp-httplib) under /api/v1, the WebSocket hub on
// its own port, the static frontend at /, over one SQLite database and a data folder.
// Every route is in one table (api_server.cc) from which /api/v1/openapi.json is made,
// so the description cannot drift from what is served.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "core/status.h"
#include "http/request_limits.h"
#include "jobs/cluster_settings.h"

namespace lakewatch {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;     // 0: any free port
  int ws_port = 8081;  // 0: any free port
  std::string data_dir = "lakewatch-data";
  // A damaged database (PRAGMA quick_check, or a table missing) is moved aside to
  // lakewatch.db.damaged-<time> and a new one begun, instead of refusing to start.
  bool new_database = false;
  std::string token;         // empty: no token (loopback only)
  bool public_read = false;  // with a token: GET routes and streams answer without it
  std::string web_dir;       // the static frontend; empty: none
  int max_running_jobs = 1;
  int max_queued_jobs = 16;
  int max_running_missions = 8;
  // Missions kept in memory while idle; the least recently used beyond are rebuilt from the
  // database when next used.
  size_t idle_mission_bytes = size_t{256} << 20;
  size_t max_body_bytes = 1 << 20;              // 413 beyond
  int max_connections = 512;                    // served at once, a thread each (ConnectionPool)
  RequestLimits request_limits;                 // each request's head and body (GuardedServer)
  size_t frame_cache_bytes = size_t{64} << 20;  // rendered frames kept in memory; 0: none
  // PEM certificate (chain) and key: HTTPS and WSS on the two ports; both or neither.
  std::string tls_cert, tls_key;
  // Behind a reverse proxy: X-Forwarded-Proto and X-Forwarded-Host name the origin the
  // page was served from (never believed otherwise: any client can send them).
  bool trust_proxy = false;
  // Where the page opens the streams on its own origin (e.g. "/ws", forwarded to the
  // WebSocket port by the proxy); empty: the WebSocket port itself.
  std::string ws_path;
  // A tile URL template ("https://tile.example/{z}/{x}/{y}.png") for the page's map view;
  // empty: no tiles (the lake's cells alone, offline).
  std::string tiles_url;
  // Where jobs run: the server's cores, or a Slurm cluster (jobs/cluster_settings.h).
  ClusterSettings cluster;
};

// The origin of a tile URL template for the page's Content-Security-Policy ("{s}" as "*"),
// or an error naming what is wrong with it.
Result<std::string> TileOrigin(const std::string& url);

// Whether a host to bind to is a loopback address (127.0.0.0/8, ::1, localhost).
bool IsLoopback(const std::string& host);

// Compares two secrets in time that does not depend on where they differ.
bool ConstantTimeEquals(const std::string& a, const std::string& b);

class ApiServer {
 public:
  // Opens the data folder and database, recovers jobs, binds both ports. Refuses a
  // non-loopback host without a token.
  static Result<std::unique_ptr<ApiServer>> Start(const ServerOptions& options);
  ~ApiServer();  // stops everything
  int port() const;
  int ws_port() const;
  void Wait();  // until Stop (from another thread or a signal)
  void Stop();
  // Serves one connection whose client sent `request` (bytes on the wire) and answers what
  // the server wrote back, in process: the fuzzer's way into the HTTP request path.
  std::string ServeBytes(std::string_view request);

 private:
  ApiServer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lakewatch
