#include "cli/serve_command.h"

#include <pthread.h>
#include <signal.h>

#include <fstream>
#include <sstream>

#include "cli/flags.h"
#include "http/api_server.h"

#ifndef LAKEWATCH_DEFAULT_WEB_DIR
#define LAKEWATCH_DEFAULT_WEB_DIR "web"
#endif

namespace lakewatch {

int ServeCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("serve",
                "Runs the dashboard server: the REST API under /api/v1 (missions, jobs, maps,\n"
                "policies; /api/v1/openapi.json describes it), WebSocket streams of missions and\n"
                "jobs on --ws-port, and the web frontend at /. State lives in --data-dir (SQLite\n"
                "and job files) and survives restarts. Stop with Ctrl-C (SIGINT) or SIGTERM.");
  flags.Add("host", "ADDR", "address to listen on; anything but loopback needs --token-file",
            "127.0.0.1");
  flags.Add("port", "N", "HTTP port (0: any free port)", "8080");
  flags.Add("ws-port", "N", "WebSocket port (0: any free port)", "8081");
  flags.Add("data-dir", "DIR", "database and job files", "lakewatch-data");
  flags.Add("token-file", "FILE",
            "file holding the bearer token every change and WebSocket must present");
  flags.Add("max-running-jobs", "N", "jobs run at once (the rest wait, PENDING)", "1");
  flags.Add("web-dir", "DIR", "the static frontend", LAKEWATCH_DEFAULT_WEB_DIR);
  flags.Add("frame-cache-mb", "MB",
            "rendered map frames kept in memory (least recently used first out; 0: none)", "64");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  ServerOptions options;
  options.host = flags.Get("host");
  Result<int64_t> port = flags.GetInt("port", 0, 65535);
  if (!port.ok()) return fail(port.message());
  Result<int64_t> ws_port = flags.GetInt("ws-port", 0, 65535);
  if (!ws_port.ok()) return fail(ws_port.message());
  Result<int64_t> jobs = flags.GetInt("max-running-jobs", 1, 64);
  if (!jobs.ok()) return fail(jobs.message());
  options.port = static_cast<int>(port.value());
  options.ws_port = static_cast<int>(ws_port.value());
  options.max_running_jobs = static_cast<int>(jobs.value());
  Result<int64_t> cache_mb = flags.GetInt("frame-cache-mb", 0, 65536);
  if (!cache_mb.ok()) return fail(cache_mb.message());
  options.frame_cache_bytes = static_cast<size_t>(cache_mb.value()) << 20;
  options.data_dir = flags.Get("data-dir");
  options.web_dir = flags.Get("web-dir");
  if (flags.Has("token-file")) {
    std::ifstream in(flags.Get("token-file"));
    if (!in) return fail(flags.Get("token-file") + ": cannot read the token file");
    std::stringstream s;
    s << in.rdbuf();
    options.token = s.str();
    while (!options.token.empty() && std::isspace(static_cast<unsigned char>(options.token.back())))
      options.token.pop_back();
    if (options.token.size() < 16)
      return fail(flags.Get("token-file") + ": the token must have at least 16 characters");
  }
  // Signals are taken by this thread alone (sigwait below), never by the server's.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  Result<std::unique_ptr<ApiServer>> server = ApiServer::Start(options);
  if (!server.ok()) return fail(server.message());
  out << "lakewatch serve: http://" << options.host << ":" << server.value()->port()
      << "/  (API /api/v1, WebSocket ws://" << options.host << ":" << server.value()->ws_port()
      << ", data " << options.data_dir << (options.token.empty() ? "" : ", token required") << ")"
      << std::endl;
  int signal = 0;
  sigwait(&signals, &signal);
  out << "lakewatch serve: stopping (signal " << signal << ")" << std::endl;
  server.value()->Stop();
  return 0;
}

}  // namespace lakewatch
