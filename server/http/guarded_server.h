// The HTTP server with limits on each request's head. httplib (Debian's 0.11.4, a compiled
// library) reads a request's line and headers with a timeout between two bytes only, and
// as many header lines as a client sends: one client trickling a byte every few seconds
// holds a thread for ever, and a million header lines are a million strings in memory.
// GuardedServer serves each connection itself (httplib's routing and handlers stay): the
// bytes pass through a stream that holds the head to a deadline, a field count and a size,
// and the body to its own deadline, answering 408, 414 or 431 in words when one is passed.
// The same loop serves TLS (OpenSSL directly) and, for the fuzzer and the tests, bytes in
// memory. Each client address holds a bounded share of the connections (503 beyond).
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

#include "core/status.h"
#include "http/request_limits.h"

// After the project's headers: <httplib.h> pulls in <resolv.h> (see api_server_impl.h).
#include <httplib.h>

typedef struct ssl_ctx_st SSL_CTX;

namespace lakewatch {

class Connection;

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(const RequestLimits& limits);
  ~GuardedServer() override;

  // Serves HTTPS from now on: the PEM certificate (chain) and its key, refused in words.
  Status UseTls(const std::string& cert_file, const std::string& key_file);
  bool tls() const { return tls_ != nullptr; }

  // From a handler: the connection this request came on is closed once it is answered (a
  // request whose framing is in doubt: what follows it cannot be trusted to be a request).
  static void CloseAfterThisAnswer();

  // Serves one connection whose client sent `request` (one or more requests, as bytes on
  // the wire) and answers what the server wrote back: the HTTP request path in process,
  // without a socket (the fuzzer's and tests' way in).
  std::string ServeBytes(std::string_view request);

 private:
  bool process_and_close_socket(socket_t sock) override;
  // httplib's keep-alive loop over our stream: a request at a time while the client keeps
  // the connection and the server runs.
  bool ServeConnection(Connection& connection);

  // A share of the connections for the peer of `sock`; false when its address holds all
  // it may (RequestLimits::max_connections_per_address). `address` gets the peer's.
  bool TakeShare(socket_t sock, std::string& address);
  void GiveShare(const std::string& address);

  const RequestLimits limits_;
  SSL_CTX* tls_ = nullptr;
  std::mutex shares_mutex_;
  std::unordered_map<std::string, size_t> open_by_address_;
};

}  // namespace lakewatch
