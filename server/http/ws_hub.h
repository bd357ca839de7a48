// The WebSocket side of the API (websocketpp + standalone asio, on its own port and
// its own thread; httplib 0.11 has no WebSocket). A client connects to
//   ws://HOST:WS_PORT/missions/<id>   every step of the mission, from step 0, in order
//   ws://HOST:WS_PORT/jobs/<id>       the job's state, progress, logs and metrics
// (wss:// with a certificate; a reverse proxy may also forward a path of the page's origin,
// e.g. /ws/..., to it).
// The upgrade is checked like an HTTP request (Host, Origin, and the bearer token when
// the server has one: an Authorization header, or for browsers, which cannot set one,
// the subprotocol "bearer.<token>"). The hub never runs a simulation: it only forwards
// what the services publish, each payload encoded once for all subscribers.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "common/publisher.h"
#include "core/status.h"

namespace lakewatch {

struct WsHubOptions {
  std::string host = "127.0.0.1";
  int port = 0;                   // 0: any free port
  std::string tls_cert, tls_key;  // PEM files: wss:// instead of ws://
  // Whether an upgrade request may proceed, from its headers (Host, Origin, Authorization,
  // Sec-WebSocket-Protocol, X-Forwarded-*).
  std::function<bool(const std::function<std::string(const std::string& name)>& header)> allowed;
  // On a new subscriber of `topic` (its URL's query after '?' in `query`, e.g. "from=40"):
  // send what came before with `send`, then call `subscribe` (under whatever lock keeps the
  // two in order). A failure (no such topic, a bad query) closes the connection with its
  // message.
  std::function<Status(const std::string& topic, const std::string& query,
                       const std::function<void(const std::string&)>& send,
                       const std::function<void()>& subscribe)>
      on_subscribe;
  // Whether the topic exists (checked before the upgrade completes: 404 otherwise).
  std::function<bool(const std::string& topic)> exists;
  // A subscriber whose unsent messages would pass this many bytes is closed (1013, "try
  // again later") instead of growing the server's memory; it may reconnect, and gets the
  // backlog again.
  size_t max_backlog_bytes = size_t{16} << 20;
};

class WsHub : public Publisher {
 public:
  // `tls`: wss:// (Start's options then name the certificate and key). Publishing works
  // from construction on (to no one until Start).
  explicit WsHub(bool tls = false);
  ~WsHub() override;
  Status Start(const WsHubOptions& options);  // binds and starts the thread
  void Stop();
  int port() const;
  void Publish(const std::string& topic, const std::string& payload) override;
  int subscribers(const std::string& topic) const;

  struct Impl;  // plain or TLS

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace lakewatch
