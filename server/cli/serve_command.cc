#include "cli/serve_command.h"

#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "http/api_server.h"

#ifndef LAKEWATCH_DEFAULT_WEB_DIR
#define LAKEWATCH_DEFAULT_WEB_DIR "web"
#endif

namespace lakewatch {

namespace {

// Characters a token may hold: those of an HTTP token that also survive a WebSocket
// subprotocol ("bearer.<token>") and a cookie unquoted.
bool TokenCharacter(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ||
         c == '~' || c == '+';
}

Result<std::string> ReadToken(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::InvalidArgument(path + ": cannot read the token file");
  std::stringstream s;
  s << in.rdbuf();
  std::string token = s.str();
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.size() < 16)
    return Status::InvalidArgument(path + ": the token must have at least 16 characters");
  for (char c : token)
    if (!TokenCharacter(c))
      return Status::InvalidArgument(path + ": a token holds letters, digits and - _ . ~ + only");
  return token;
}

// 32 random bytes from the kernel, as 64 hex digits.
Result<std::string> NewToken() {
  std::ifstream random("/dev/urandom", std::ios::binary);
  unsigned char bytes[32];
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    return Status::IoError("serve: cannot read /dev/urandom to make a token");
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) token += {kHex[b >> 4], kHex[b & 15]};
  return token;
}

}  // namespace

int ServeCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  // One glibc arena a core, not eight: each of the server's many threads (connections,
  // missions, renders) would draw from its own arena and each arena keep its high-water
  // mark. Measured by the soak (bench/soak.mjs, 300 s): RSS +23 % with glibc's default,
  // +1.7 % with two arenas on two cores, the heap itself flat in both (docs/server.md).
  mallopt(M_ARENA_MAX, static_cast<int>(std::max(2u, std::thread::hardware_concurrency())));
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
  flags.AddSwitch("new-database",
                  "if DIR's database is damaged, keep it aside as lakewatch.db.damaged-TIME and "
                  "begin a new one (without it, a damaged database is refused at start)");
  flags.Add("token-file", "FILE",
            "file holding the token every API request and WebSocket must present (letters, "
            "digits, - _ . ~ +; at least 16)");
  flags.AddSwitch("print-token",
                  "print the token at start; without --token-file, use DIR/token from --data-dir, "
                  "made on first start");
  flags.AddSwitch("public-read",
                  "with a token: GET routes and streams answer without it (only changes need it)");
  flags.Add("tls-cert", "FILE",
            "PEM certificate (chain): HTTPS on --port and WSS on --ws-port (with --tls-key)");
  flags.Add("tls-key", "FILE", "PEM private key of --tls-cert");
  flags.AddSwitch("trust-proxy",
                  "behind a reverse proxy: believe its X-Forwarded-Proto and X-Forwarded-Host "
                  "for the Origin check (only when the proxy alone can reach this server)");
  flags.Add("ws-path", "PATH",
            "the page opens the streams at this path of its own origin (e.g. /ws, which the "
            "proxy forwards to --ws-port) instead of on --ws-port");
  flags.Add("tiles", "URL",
            "tile URL template for the page's map view, e.g. a local tile server's "
            "http://HOST/{z}/{x}/{y}.png (default: none, the lake's cells alone)");
  flags.Add("max-running-jobs", "N", "jobs run at once (the rest wait, PENDING)", "1");
  flags.Add("max-connections", "N",
            "HTTP connections served at once, each on its own thread (beyond: they wait); "
            "a request may have 100 header fields and 64 KiB of request line and headers "
            "(431 beyond), a body of 1 MiB, chunked or not (413), and a read waits 5 s at "
            "most for the next byte",
            "512");
  flags.Add("max-connections-per-address", "N",
            "HTTP connections one client address may hold at once (503 beyond, at once), so "
            "that one address cannot take every thread; behind --trust-proxy the proxy is one "
            "address: the default is then --max-connections (limit clients in the proxy)",
            "64");
  flags.Add("head-timeout", "S",
            "seconds from a request's first byte to the end of its headers (408 beyond)", "10");
  flags.Add("body-timeout", "S",
            "seconds for a request's body once its headers are in (408 beyond)", "60");
  flags.Add("idle-missions-mb", "MB",
            "idle missions kept in memory; beyond, the least recently used are rebuilt from the "
            "database when next used",
            "256");
  flags.Add("executor", "local|slurm",
            "where a job that names no executor runs: on this machine's cores, or submitted "
            "to Slurm (sbatch; needs --cluster-dir)",
            "local");
  flags.Add("cluster-dir", "DIR",
            "a folder every Slurm node sees at the same path: each cluster job's spec, logs, "
            "checkpoints and results (jobs may then ask for \"executor\": \"slurm\")");
  flags.Add("cluster-config", "FILE",
            "cluster settings as JSON: executor, cluster_dir, binary, partition, account, "
            "time_limit, cpus_per_task, poll_seconds, max_resubmits (flags override it)");
  flags.Add("cluster-binary", "PATH",
            "the lakewatch binary as the nodes run it (default: this binary's path)");
  flags.Add("slurm-partition", "NAME", "sbatch --partition (default: Slurm's)");
  flags.Add("slurm-account", "NAME", "sbatch --account (default: Slurm's)");
  flags.Add("slurm-time", "LIMIT",
            "sbatch --time, e.g. 90 or 04:00:00; a job cut by it is resubmitted and resumes "
            "from its checkpoint (default: the partition's)");
  flags.Add("slurm-cpus-per-task", "N", "sbatch --cpus-per-task", "1");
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
  Result<int64_t> connections = flags.GetInt("max-connections", 16, 4096);
  if (!connections.ok()) return fail(connections.message());
  options.max_connections = static_cast<int>(connections.value());
  Result<int64_t> per_address = flags.GetInt("max-connections-per-address", 1, 4096);
  if (!per_address.ok()) return fail(per_address.message());
  options.request_limits.max_connections_per_address =
      flags.Has("max-connections-per-address") || !flags.Switch("trust-proxy")
          ? static_cast<size_t>(per_address.value())
          : static_cast<size_t>(options.max_connections);
  Result<int64_t> head_timeout = flags.GetInt("head-timeout", 1, 3600);
  if (!head_timeout.ok()) return fail(head_timeout.message());
  options.request_limits.head_deadline = std::chrono::seconds(head_timeout.value());
  Result<int64_t> body_timeout = flags.GetInt("body-timeout", 1, 3600);
  if (!body_timeout.ok()) return fail(body_timeout.message());
  options.request_limits.body_deadline = std::chrono::seconds(body_timeout.value());
  Result<int64_t> cache_mb = flags.GetInt("frame-cache-mb", 0, 65536);
  if (!cache_mb.ok()) return fail(cache_mb.message());
  options.frame_cache_bytes = static_cast<size_t>(cache_mb.value()) << 20;
  Result<int64_t> idle_mb = flags.GetInt("idle-missions-mb", 0, 1 << 20);
  if (!idle_mb.ok()) return fail(idle_mb.message());
  options.idle_mission_bytes = static_cast<size_t>(idle_mb.value()) << 20;
  options.data_dir = flags.Get("data-dir");
  options.new_database = flags.Switch("new-database");
  options.web_dir = flags.Get("web-dir");
  std::string token_file = flags.Has("token-file") ? flags.Get("token-file") : "";
  if (token_file.empty() && flags.Has("print-token")) {
    token_file = options.data_dir + "/token";
    if (!std::filesystem::exists(token_file)) {
      Result<std::string> made = NewToken();
      if (!made.ok()) return fail(made.message());
      std::error_code ec;
      std::filesystem::create_directories(options.data_dir, ec);
      // Readable by its owner only, from the first byte written.
      const mode_t umask_before = ::umask(077);
      Status st = WriteFileAtomically(token_file, made.value() + "\n");
      ::umask(umask_before);
      if (!st.ok()) return fail(st.message());
      out << "lakewatch serve: made a new token in " << token_file << std::endl;
    }
  }
  if (!token_file.empty()) {
    Result<std::string> token = ReadToken(token_file);
    if (!token.ok()) return fail(token.message());
    options.token = token.take();
  }
  if (flags.Has("tls-cert") != flags.Has("tls-key"))
    return fail("serve: --tls-cert and --tls-key go together");
  options.tls_cert = flags.Has("tls-cert") ? flags.Get("tls-cert") : "";
  options.tls_key = flags.Has("tls-key") ? flags.Get("tls-key") : "";
  options.trust_proxy = flags.Has("trust-proxy");
  options.ws_path = flags.Has("ws-path") ? flags.Get("ws-path") : "";
  if (!options.ws_path.empty()) {
    while (options.ws_path.size() > 1 && options.ws_path.back() == '/') options.ws_path.pop_back();
    if (options.ws_path[0] != '/' || options.ws_path.find_first_of("?#\"' <>") != std::string::npos)
      return fail("serve: --ws-path: expected a path such as /ws");
  }
  options.tiles_url = flags.Has("tiles") ? flags.Get("tiles") : "";
  options.public_read = flags.Has("public-read");
  if (flags.Has("cluster-config")) {
    Result<nlohmann::json> read = ReadJsonFile(flags.Get("cluster-config"), "cluster config");
    if (!read.ok()) return fail(read.message());
    Status st = ApplyClusterJson(read.value().dump(), options.cluster);
    if (!st.ok()) return fail(flags.Get("cluster-config") + ": " + st.message());
  }
  if (flags.Has("executor")) options.cluster.executor = flags.Get("executor");
  if (options.cluster.executor != "local" && options.cluster.executor != "slurm")
    return fail("serve: --executor: expected local or slurm");
  if (flags.Has("cluster-dir")) options.cluster.dir = flags.Get("cluster-dir");
  if (flags.Has("cluster-binary")) options.cluster.binary = flags.Get("cluster-binary");
  if (flags.Has("slurm-partition")) options.cluster.partition = flags.Get("slurm-partition");
  if (flags.Has("slurm-account")) options.cluster.account = flags.Get("slurm-account");
  if (flags.Has("slurm-time")) {
    options.cluster.time_limit = flags.Get("slurm-time");
    Status st = CheckSlurmTimeLimit(options.cluster.time_limit, "serve: --slurm-time");
    if (!st.ok()) return fail(st.message());
  }
  if (flags.Has("slurm-cpus-per-task")) {
    Result<int64_t> cpus = flags.GetInt("slurm-cpus-per-task", 1, 1024);
    if (!cpus.ok()) return fail(cpus.message());
    options.cluster.cpus_per_task = static_cast<int>(cpus.value());
  }
  if (options.cluster.executor == "slurm" && !options.cluster.has_cluster())
    return fail("serve: --executor slurm needs --cluster-dir DIR (a folder the nodes share)");
  if (options.cluster.has_cluster()) {
    std::error_code ec;
    std::filesystem::create_directories(options.cluster.dir, ec);
    if (ec) return fail("serve: --cluster-dir " + options.cluster.dir + ": " + ec.message());
    options.cluster.dir =
        std::filesystem::absolute(options.cluster.dir).lexically_normal().string();
    while (options.cluster.dir.size() > 1 && options.cluster.dir.back() == '/')
      options.cluster.dir.pop_back();
  }
  if (options.public_read && options.token.empty())
    return fail("serve: --public-read opens the reads of a server with a token; give --token-file");
  // Signals are taken by this thread alone (sigwait below), never by the server's.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  Result<std::unique_ptr<ApiServer>> server = ApiServer::Start(options);
  if (!server.ok()) return fail(server.message());
  if (flags.Has("print-token")) out << "lakewatch serve: token " << options.token << std::endl;
  const bool tls = !options.tls_cert.empty();
  out << "lakewatch serve: " << (tls ? "https://" : "http://") << options.host << ":"
      << server.value()->port() << "/  (API /api/v1, WebSocket " << (tls ? "wss://" : "ws://")
      << options.host << ":" << server.value()->ws_port()
      << (options.ws_path.empty() ? "" : ", page streams at " + options.ws_path + "/") << ", data "
      << options.data_dir << (options.token.empty() ? "" : ", token required") << ")" << std::endl;
  if (options.trust_proxy)
    out << "lakewatch serve: --trust-proxy: X-Forwarded-Proto/Host are believed" << std::endl;
  if (options.public_read)
    out << "lakewatch serve: --public-read: every GET route and stream answers without the token"
        << std::endl;
  if (options.cluster.has_cluster())
    out << "lakewatch serve: cluster jobs go to Slurm, shared folder " << options.cluster.dir
        << "; jobs run " << (options.cluster.executor == "slurm" ? "on Slurm" : "here")
        << " unless they say otherwise" << std::endl;
  int signal = 0;
  sigwait(&signals, &signal);
  out << "lakewatch serve: stopping (signal " << signal << ")" << std::endl;
  server.value()->Stop();
  return 0;
}

}  // namespace lakewatch
