#include "http/guarded_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

namespace lakewatch {

namespace {

using Clock = std::chrono::steady_clock;

// Waits until `events` may be done on `fd` or `until` passes; true when they may.
bool PollUntil(int fd, short events, Clock::time_point until) {
  while (true) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now()).count();
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, static_cast<int>(std::clamp<long long>(left, 0, INT_MAX)));
    if (n > 0) return true;
    if (n == 0 || errno != EINTR) return false;
  }
}

void Address(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage a{};
  socklen_t size = sizeof a;
  const int got = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &size)
                       : ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size);
  char host[NI_MAXHOST], service[NI_MAXSERV];
  if (got != 0 || ::getnameinfo(reinterpret_cast<sockaddr*>(&a), size, host, sizeof host, service,
                                sizeof service, NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return;
  ip = host;
  port = std::atoi(service);
}

}  // namespace

// One client's connection: its bytes in, read ahead into a buffer that outlives each
// request's stream (a client may send its next request before this one is answered).
class Connection {
 public:
  virtual ~Connection() = default;
  // What has arrived, waiting until `until` at most: bytes, 0 at the end, -1 on an error or
  // when `until` passed.
  virtual ssize_t Receive(char* data, size_t size, Clock::time_point until) = 0;
  virtual ssize_t Send(const char* data, size_t size, Clock::time_point until) = 0;
  // Whether a byte may be read before `until`, asking `keep_running` now and then.
  virtual bool Readable(Clock::time_point until, const std::function<bool()>& keep_running) = 0;
  virtual socket_t socket() const { return INVALID_SOCKET; }

  bool Buffered() const { return begin_ < end_; }
  // Reads more into the empty buffer: what Receive answers.
  ssize_t Fill(Clock::time_point until) {
    begin_ = end_ = 0;
    const ssize_t n = Receive(buffer_.data(), buffer_.size(), until);
    if (n > 0) end_ = static_cast<size_t>(n);
    return n;
  }
  size_t Take(char* data, size_t size) {
    const size_t n = std::min(size, end_ - begin_);
    std::memcpy(data, buffer_.data() + begin_, n);
    begin_ += n;
    return n;
  }

  std::string peer_ip, local_ip;
  int peer_port = 0, local_port = 0;
  bool refused = false;  // a request was answered with an error by the stream itself

 private:
  std::vector<char> buffer_ = std::vector<char>(16 * 1024);
  size_t begin_ = 0, end_ = 0;
};

namespace {

// Waits in slices, so that a server that stops is noticed within one.
bool ReadableInSlices(const std::function<bool(Clock::time_point)>& wait, Clock::time_point until,
                      const std::function<bool()>& keep_running) {
  constexpr auto kSlice = std::chrono::milliseconds(50);
  while (keep_running()) {
    const Clock::time_point slice_end = std::min(until, Clock::now() + kSlice);
    if (wait(slice_end)) return true;
    if (slice_end >= until) return false;
  }
  return false;
}

class SocketConnection : public Connection {
 public:
  explicit SocketConnection(socket_t fd) : fd_(fd) {
    Address(fd, true, peer_ip, peer_port);
    Address(fd, false, local_ip, local_port);
  }
  ssize_t Receive(char* data, size_t size, Clock::time_point until) override {
    while (PollUntil(fd_, POLLIN, until)) {
      const ssize_t n = ::recv(fd_, data, size, MSG_DONTWAIT);
      if (n >= 0) return n;
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
    return -1;
  }
  ssize_t Send(const char* data, size_t size, Clock::time_point until) override {
    while (PollUntil(fd_, POLLOUT, until)) {
      const ssize_t n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n >= 0) return n;
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
    return -1;
  }
  bool Readable(Clock::time_point until, const std::function<bool()>& keep_running) override {
    if (Buffered()) return true;
    return ReadableInSlices([this](Clock::time_point t) { return PollUntil(fd_, POLLIN, t); },
                            until, keep_running);
  }
  socket_t socket() const override { return fd_; }

 private:
  const socket_t fd_;
};

// TLS over a non-blocking socket: OpenSSL says which way it must wait, and it waits there
// until the deadline at most.
class TlsConnection : public Connection {
 public:
  TlsConnection(socket_t fd, SSL_CTX* context) : fd_(fd), ssl_(SSL_new(context)) {
    Address(fd, true, peer_ip, peer_port);
    Address(fd, false, local_ip, local_port);
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    if (ssl_) SSL_set_fd(ssl_, fd);
  }
  ~TlsConnection() override {
    if (ssl_ && handshaken_) SSL_shutdown(ssl_);  // one try: the peer may be gone
    if (ssl_) SSL_free(ssl_);
    ERR_clear_error();
  }
  bool Handshake(Clock::time_point until) {
    if (!ssl_) return false;
    handshaken_ = Retry([this] { return SSL_accept(ssl_); }, until) > 0;
    return handshaken_;
  }
  ssize_t Receive(char* data, size_t size, Clock::time_point until) override {
    const int n = Retry(
        [&] { return SSL_read(ssl_, data, static_cast<int>(std::min<size_t>(size, INT_MAX))); },
        until);
    return n > 0 ? n : (n == 0 ? 0 : -1);
  }
  ssize_t Send(const char* data, size_t size, Clock::time_point until) override {
    const int n = Retry(
        [&] { return SSL_write(ssl_, data, static_cast<int>(std::min<size_t>(size, INT_MAX))); },
        until);
    return n > 0 ? n : -1;
  }
  bool Readable(Clock::time_point until, const std::function<bool()>& keep_running) override {
    if (Buffered() || SSL_pending(ssl_) > 0) return true;
    return ReadableInSlices([this](Clock::time_point t) { return PollUntil(fd_, POLLIN, t); },
                            until, keep_running);
  }
  socket_t socket() const override { return fd_; }

 private:
  // Calls `op` until it is done, waiting for the socket as OpenSSL asks: its result, 0
  // when the peer closed, -1 on an error or at `until`.
  int Retry(const std::function<int()>& op, Clock::time_point until) {
    while (true) {
      const int n = op();
      if (n > 0) return n;
      switch (SSL_get_error(ssl_, n)) {
        case SSL_ERROR_WANT_READ:
          if (!PollUntil(fd_, POLLIN, until)) return -1;
          break;
        case SSL_ERROR_WANT_WRITE:
          if (!PollUntil(fd_, POLLOUT, until)) return -1;
          break;
        case SSL_ERROR_ZERO_RETURN:
          return 0;
        default:
          ERR_clear_error();
          return -1;
      }
    }
  }

  const socket_t fd_;
  SSL* ssl_;
  bool handshaken_ = false;
};

// The client's bytes from memory, the server's answer into a string.
class MemoryConnection : public Connection {
 public:
  explicit MemoryConnection(std::string_view input) : input_(input) {
    peer_ip = local_ip = "127.0.0.1";
  }
  ssize_t Receive(char* data, size_t size, Clock::time_point) override {
    const size_t n = std::min(size, input_.size() - position_);
    std::memcpy(data, input_.data() + position_, n);
    position_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t Send(const char* data, size_t size, Clock::time_point) override {
    output.append(data, size);
    return static_cast<ssize_t>(size);
  }
  bool Readable(Clock::time_point, const std::function<bool()>&) override {
    return Buffered() || position_ < input_.size();
  }
  std::string output;

 private:
  std::string_view input_;
  size_t position_ = 0;
};

// One request's bytes as httplib reads them. Until the blank line that ends the headers,
// every byte is counted (head size, header lines) and every wait ends at the head's
// deadline; then the body's. A limit passed is answered here, once, and the stream fails
// from then on (httplib's own answer to the failed read is not sent).
class GuardedStream : public httplib::Stream {
 public:
  GuardedStream(Connection& connection, const RequestLimits& limits,
                std::chrono::microseconds read_timeout, std::chrono::microseconds write_timeout)
      : connection_(connection),
        limits_(limits),
        read_timeout_(read_timeout),
        write_timeout_(write_timeout),
        head_until_(Clock::now() + limits.head_deadline) {}

  bool is_readable() const override {
    return connection_.Readable(Clock::now() + read_timeout_, [] { return true; });
  }
  bool is_writable() const override { return !answered_; }

  ssize_t read(char* data, size_t size) override {
    if (answered_) return -1;
    if (!connection_.Buffered()) {
      const Clock::time_point phase_until = in_head_ ? head_until_ : body_until_;
      const ssize_t n = connection_.Fill(std::min(Clock::now() + read_timeout_, phase_until));
      if (n < 0 && Clock::now() >= phase_until) {
        Refuse(408, "Request Timeout", "request_timeout",
               std::string(in_head_ ? "the request's line and headers" : "the request's body") +
                   " did not arrive within " +
                   std::to_string(
                       (in_head_ ? limits_.head_deadline : limits_.body_deadline).count() / 1000) +
                   " s");
      }
      if (n <= 0) return n;
    }
    const size_t n = connection_.Take(data, size);
    if (in_head_) {
      if (!CountHead(data, n)) return -1;
    } else if ((body_bytes_ += n) > limits_.max_body_wire_bytes) {
      Refuse(413, "Payload Too Large", "payload_too_large",
             "the request's body is over " + std::to_string(limits_.max_body_wire_bytes) +
                 " bytes on the wire");
      return -1;
    }
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* data, size_t size) override {
    if (answered_) return -1;
    return connection_.Send(data, size, Clock::now() + write_timeout_);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.peer_ip;
    port = connection_.peer_port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = connection_.local_ip;
    port = connection_.local_port;
  }
  socket_t socket() const override { return connection_.socket(); }

 private:
  // Counts the head's bytes and lines; false (and answered) when a limit is passed.
  bool CountHead(const char* data, size_t size) {
    for (size_t k = 0; k < size; ++k) {
      if (++head_bytes_ > limits_.max_head_bytes) {
        if (lines_ == 0)
          Refuse(414, "URI Too Long", "uri_too_long",
                 "the request line is longer than " + std::to_string(limits_.max_head_bytes) +
                     " bytes");
        else
          Refuse(431, "Request Header Fields Too Large", "headers_too_large",
                 "the request's headers are larger than " + std::to_string(limits_.max_head_bytes) +
                     " bytes");
        return false;
      }
      // Lines end in CRLF (RFC 9112 §2.2): a bare LF or CR is a framing two parsers may read
      // two ways (one of them a proxy's), so the request is refused and the connection ends.
      const bool after_cr = last_was_cr_;
      last_was_cr_ = data[k] == '\r';
      if ((data[k] == '\n') != after_cr) {
        Refuse(400, "Bad Request", "bad_framing",
               std::string("a line of the request's head ends in a bare ") +
                   (after_cr ? "CR" : "LF") + ": lines end in CRLF (RFC 9112 section 2.2)");
        return false;
      }
      if (data[k] == '\n') {
        if (line_bytes_ == 0 && lines_ > 0) {  // the blank line: the body follows
          in_head_ = false;
          body_until_ = Clock::now() + limits_.body_deadline;
          return true;
        }
        if (++lines_ > limits_.max_header_fields + 1) {  // the request line and the fields
          Refuse(431, "Request Header Fields Too Large", "headers_too_large",
                 "a request may have " + std::to_string(limits_.max_header_fields) +
                     " header fields at most");
          return false;
        }
        line_bytes_ = 0;
      } else if (data[k] != '\r') {
        ++line_bytes_;
      }
    }
    return true;
  }
  void Refuse(int status, const char* reason, const char* code, const std::string& message) {
    nlohmann::json error{{"error_code", code}, {"message", message}};
    const std::string body = error.dump();
    const std::string answer =
        "HTTP/1.1 " + std::to_string(status) + " " + reason +
        "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
        "\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n\r\n" + body;
    const Clock::time_point until = Clock::now() + std::chrono::seconds(1);
    for (size_t sent = 0; sent < answer.size();) {
      const ssize_t n = connection_.Send(answer.data() + sent, answer.size() - sent, until);
      if (n <= 0) break;
      sent += static_cast<size_t>(n);
    }
    answered_ = true;
    connection_.refused = true;
  }

  Connection& connection_;
  const RequestLimits& limits_;
  const std::chrono::microseconds read_timeout_, write_timeout_;
  const Clock::time_point head_until_;
  Clock::time_point body_until_{};
  bool in_head_ = true;
  bool last_was_cr_ = false;
  bool answered_ = false;
  size_t head_bytes_ = 0, lines_ = 0, line_bytes_ = 0, body_bytes_ = 0;
};

}  // namespace

GuardedServer::GuardedServer(const RequestLimits& limits) : limits_(limits) {}

GuardedServer::~GuardedServer() {
  if (tls_) SSL_CTX_free(tls_);
}

Status GuardedServer::UseTls(const std::string& cert_file, const std::string& key_file) {
  SSL_CTX* context = SSL_CTX_new(TLS_server_method());
  if (!context) return Status::Internal("serve: OpenSSL cannot make a TLS context");
  SSL_CTX_set_min_proto_version(context, TLS1_2_VERSION);
  SSL_CTX_set_options(context, SSL_OP_NO_COMPRESSION | SSL_OP_NO_RENEGOTIATION);
  if (SSL_CTX_use_certificate_chain_file(context, cert_file.c_str()) != 1 ||
      SSL_CTX_use_PrivateKey_file(context, key_file.c_str(), SSL_FILETYPE_PEM) != 1 ||
      SSL_CTX_check_private_key(context) != 1) {
    ERR_clear_error();
    SSL_CTX_free(context);
    return Status::InvalidArgument("serve: cannot use the TLS certificate " + cert_file +
                                   " with the key " + key_file +
                                   " (both PEM files, readable, the key the certificate's?)");
  }
  if (tls_) SSL_CTX_free(tls_);
  tls_ = context;
  return Status::Ok();
}

namespace {
// Set by CloseAfterThisAnswer: the handlers run on the thread that serves the connection.
thread_local bool close_after_answer = false;
}  // namespace

void GuardedServer::CloseAfterThisAnswer() { close_after_answer = true; }

bool GuardedServer::ServeConnection(Connection& connection) {
  const std::function<bool()> running = [this] { return svr_sock_ != INVALID_SOCKET; };
  const std::chrono::microseconds read_timeout =
      std::chrono::seconds(read_timeout_sec_) + std::chrono::microseconds(read_timeout_usec_);
  const std::chrono::microseconds write_timeout =
      std::chrono::seconds(write_timeout_sec_) + std::chrono::microseconds(write_timeout_usec_);
  bool served = false;
  for (size_t left = keep_alive_max_count_; left > 0 && running(); --left) {
    const Clock::time_point idle_until =
        Clock::now() + std::chrono::seconds(left == keep_alive_max_count_
                                                ? read_timeout_sec_
                                                : keep_alive_timeout_sec_);
    if (!connection.Readable(idle_until, running)) break;
    GuardedStream stream(connection, limits_, read_timeout, write_timeout);
    bool closed = false;
    close_after_answer = false;
    served = process_request(stream, left == 1, closed, nullptr);
    if (close_after_answer) {
      close_after_answer = false;
      connection.refused = true;  // what the client sent after it is read and dropped
      break;
    }
    if (!served || closed) break;
  }
  return served;
}

bool GuardedServer::TakeShare(socket_t sock, std::string& address) {
  int port = 0;
  Address(sock, true, address, port);
  std::lock_guard<std::mutex> lock(shares_mutex_);
  size_t& open = open_by_address_[address];
  if (open >= limits_.max_connections_per_address) {
    if (open == 0) open_by_address_.erase(address);
    return false;
  }
  ++open;
  return true;
}

void GuardedServer::GiveShare(const std::string& address) {
  std::lock_guard<std::mutex> lock(shares_mutex_);
  const auto it = open_by_address_.find(address);
  if (it != open_by_address_.end() && --it->second == 0) open_by_address_.erase(it);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  std::string address;
  if (!TakeShare(sock, address)) {
    // Answered at once and never read, so that the thread is free again in microseconds. A
    // TLS client gets no words (they would cost a handshake): the connection just closes.
    if (!tls_) {
      const std::string words = "too many connections from " + address + " (" +
                                std::to_string(limits_.max_connections_per_address) +
                                " open, the most one address may hold): close some and retry";
      const std::string body =
          nlohmann::json{{"error_code", "too_many_connections"}, {"message", words}}.dump();
      const std::string answer =
          "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
          "Retry-After: 5\r\nConnection: close\r\nContent-Length: " +
          std::to_string(body.size()) + "\r\n\r\n" + body;
      ::send(sock, answer.data(), answer.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      // What the client sent already is dropped first: a close with unread bytes would
      // answer with a reset, which can discard the 503 before it is read.
      ::shutdown(sock, SHUT_WR);
      char sink[4096];
      while (::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0) {
      }
    }
    ::close(sock);
    return false;
  }
  struct Share {
    GuardedServer& server;
    const std::string& address;
    ~Share() { server.GiveShare(address); }
  } share{*this, address};
  bool served = false;
  bool refused = false;
  if (tls_) {
    TlsConnection connection(sock, tls_);
    if (connection.Handshake(Clock::now() + limits_.head_deadline))
      served = ServeConnection(connection);
    refused = connection.refused;
  } else {
    SocketConnection connection(sock);
    served = ServeConnection(connection);
    refused = connection.refused;
  }
  if (refused) {
    // The client may still be sending what was refused; closing now would answer its
    // bytes with a reset, which can discard our answer before it is read. Say we are done,
    // then read and drop what comes for a moment.
    ::shutdown(sock, SHUT_WR);
    const Clock::time_point until = Clock::now() + std::chrono::seconds(1);
    char sink[16 * 1024];
    for (size_t dropped = 0; dropped < (size_t{1} << 20) && PollUntil(sock, POLLIN, until);) {
      const ssize_t n = ::recv(sock, sink, sizeof sink, MSG_DONTWAIT);
      if (n <= 0 && !(n < 0 && (errno == EAGAIN || errno == EINTR))) break;
      if (n > 0) dropped += static_cast<size_t>(n);
    }
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return served;
}

std::string GuardedServer::ServeBytes(std::string_view request) {
  MemoryConnection connection(request);
  const size_t count = keep_alive_max_count_;
  for (size_t left = count; left > 0 && connection.Readable({}, [] { return true; }); --left) {
    GuardedStream stream(connection, limits_, std::chrono::seconds(1), std::chrono::seconds(1));
    bool closed = false;
    if (!process_request(stream, left == 1, closed, nullptr) || closed) break;
  }
  return connection.output;
}

}  // namespace lakewatch
