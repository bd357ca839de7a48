// The HTTP request path of a real server in this process (its database in a scratch
// folder, a token set): the bytes as a client's connection, served by GuardedServer
// through httplib's parser into the routes. Whatever comes in, the server answers with a
// status other than 500 (internal) or not at all, and goes on.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "fuzz/fuzz_target.h"
#include "http/api_server.h"

using namespace lakewatch;

namespace {
std::unique_ptr<ApiServer> server;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.token = "fuzz-token-0123456789";
  options.data_dir = (std::filesystem::temp_directory_path() /
                      ("lakewatch-fuzz-http-" + std::to_string(::getpid())))
                         .string();
  std::filesystem::remove_all(options.data_dir);
  Result<std::unique_ptr<ApiServer>> started = ApiServer::Start(options);
  fuzz::Require(started.ok(), "the server starts");
  server = started.take();
  // Stopped before asio's static error categories are destroyed (they were made during
  // Start, so an exit handler registered now runs first); the global's own destructor,
  // registered before them, would run after.
  std::atexit([] { server.reset(); });
  return 0;
}

// Each answer on the connection in turn: its status, then past its body.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The corpus names the server 127.0.0.1:8080 (its Host check wants its own port).
  std::string request = fuzz::Text(data, size);
  const std::string corpus_host = "127.0.0.1:8080";
  const std::string host = "127.0.0.1:" + std::to_string(server->port());
  for (size_t at = request.find(corpus_host); at != std::string::npos;
       at = request.find(corpus_host, at + host.size()))
    request.replace(at, corpus_host.size(), host);
  const std::string answer = server->ServeBytes(request);
  for (size_t at = 0; at + 12 <= answer.size();) {
    fuzz::Require(answer.compare(at, 9, "HTTP/1.1 ") == 0, "an answer starts with its status");
    if (answer.compare(at + 9, 3, "500") == 0) {
      std::fprintf(stderr, "fuzz: an internal error:\n%s\n", answer.substr(at, 400).c_str());
      std::abort();
    }
    const size_t head_end = answer.find("\r\n\r\n", at);
    if (head_end == std::string::npos) break;
    const std::string head = answer.substr(at, head_end - at);
    const size_t length_at = head.find("\r\nContent-Length: ");
    const size_t length =
        length_at == std::string::npos ? 0 : std::stoul(head.substr(length_at + 18, 12));
    at = head_end + 4 + length;
  }
  return 0;
}
