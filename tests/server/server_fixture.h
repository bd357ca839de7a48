// A real server for tests: ApiServer started in-process on free ports with a fresh
// data folder, an HTTP client, a raw-socket request for paths no client would send,
// and a WebSocket client that records every message.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "http/api_server.h"

// After the project's headers: <httplib.h> pulls in <resolv.h> (see api_server.cc).
#include <httplib.h>

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace lakewatch {
namespace testing {

inline std::string FreshDir(const std::string& name) {
  static int counter = 0;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("lakewatch_srv_" + std::to_string(::getpid()) +
                                                 "_" + name + "_" + std::to_string(counter++)))
          .string();
  std::filesystem::remove_all(dir);
  return dir;
}

// The real binary's `lakewatch serve` as a child process (for kill -9 tests).
struct Child {
  pid_t pid = -1;
  int port = 0;
};

// Starts `lakewatch serve` on `port` (0: a free one) and reads the port from its first line;
// its stderr goes to `err_path` (none: discarded).
inline Child StartServe(const std::string& data_dir, int port = 0,
                        const std::string& err_path = "/dev/null") {
  const std::string out = data_dir + ".out";
  std::filesystem::remove(out);
  const std::string port_text = std::to_string(port);
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    std::freopen(out.c_str(), "w", stdout);
    std::freopen(err_path.c_str(), "w", stderr);
    ::execl(LAKEWATCH_TEST_BINARY, LAKEWATCH_TEST_BINARY, "serve", "--port", port_text.c_str(),
            "--ws-port", "0", "--data-dir", data_dir.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; i < 300 && c.port == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(out);
    std::string line;
    if (std::getline(in, line)) {
      const size_t at = line.find("http://127.0.0.1:");
      if (at != std::string::npos) c.port = std::stoi(line.substr(at + 17));
    }
  }
  return c;
}

struct TestServer {
  ServerOptions options;
  std::unique_ptr<ApiServer> server;
  std::unique_ptr<httplib::Client> client;

  explicit TestServer(const std::string& name, ServerOptions o = {}) : options(std::move(o)) {
    options.port = 0;
    options.ws_port = 0;
    if (options.data_dir == ServerOptions().data_dir) options.data_dir = FreshDir(name);
    Result<std::unique_ptr<ApiServer>> s = ApiServer::Start(options);
    if (!s.ok()) ADD_FAILURE() << s.message();
    if (!s.ok()) return;
    server = s.take();
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
    client->set_read_timeout(60, 0);
  }
  ~TestServer() {
    server.reset();
    std::filesystem::remove_all(options.data_dir);
  }
  httplib::Headers Auth() const {
    if (options.token.empty()) return {};
    return {{"Authorization", "Bearer " + options.token}};
  }
  // Requests; the body of the answer parsed as JSON when it is JSON.
  struct Reply {
    int status = 0;
    nlohmann::json body;
    std::string raw;
    std::string content_type;
    httplib::Headers headers;
  };
  static Reply Wrap(const httplib::Result& r) {
    Reply out;
    if (!r) return out;
    out.status = r->status;
    out.raw = r->body;
    out.headers = r->headers;
    out.content_type = r->get_header_value("Content-Type");
    if (out.content_type.find("json") != std::string::npos && !r->body.empty())
      out.body = nlohmann::json::parse(r->body, nullptr, false);
    return out;
  }
  Reply Get(const std::string& path) { return Wrap(client->Get(path.c_str(), Auth())); }
  Reply Post(const std::string& path, const nlohmann::json& body = nlohmann::json::object()) {
    return Wrap(client->Post(path.c_str(), Auth(), body.dump(), "application/json"));
  }
  Reply PostRaw(const std::string& path, const std::string& body) {
    return Wrap(client->Post(path.c_str(), Auth(), body, "application/json"));
  }
  Reply Patch(const std::string& path, const nlohmann::json& body) {
    return Wrap(client->Patch(path.c_str(), Auth(), body.dump(), "application/json"));
  }
  Reply Delete(const std::string& path) { return Wrap(client->Delete(path.c_str(), Auth())); }

  // One request written byte for byte (paths with %, .., NUL), answer's status code.
  int Raw(const std::string& request_line_path, const std::string& method = "GET") const {
    std::string req = method + " " + request_line_path +
                      " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server->port()) +
                      "\r\nConnection: close\r\n";
    if (method != "GET") req += "Content-Length: 0\r\n";
    for (const auto& [k, v] : Auth()) req += k + ": " + v + "\r\n";
    req += "\r\n";
    return RawRequest(req);
  }
  // A whole request sent as it is; the answer's status code (-1: none).
  int RawRequest(const std::string& req) const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(server->port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd);
      return -1;
    }
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string answer;
    char buf[4096];
    for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) answer.append(buf, n);
    ::close(fd);
    if (answer.size() < 12) return -1;
    return std::stoi(answer.substr(9, 3));
  }

  // Polls GET path until pred(body) or the timeout.
  template <typename Pred>
  nlohmann::json WaitFor(const std::string& path, Pred pred, double seconds = 60) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    nlohmann::json last;
    while (std::chrono::steady_clock::now() < end) {
      last = Get(path).body;
      if (pred(last)) return last;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "timed out waiting on " << path << ": " << last.dump();
    return last;
  }
};

// A WebSocket client on its own thread that keeps every text message.
class WsClient {
 public:
  using Client = websocketpp::client<websocketpp::config::asio_client>;
  // Connects to ws://127.0.0.1:port/path with extra headers; `opened` tells whether the
  // upgrade succeeded (false on a refusal).
  WsClient(int port, const std::string& path,
           const std::vector<std::pair<std::string, std::string>>& headers = {}) {
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_open_handler([this](websocketpp::connection_hdl) { Signal(1); });
    client_.set_fail_handler([this](websocketpp::connection_hdl) { Signal(-1); });
    client_.set_close_handler([this](websocketpp::connection_hdl) { Signal(-2); });
    client_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr msg) {
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.push_back(msg->get_payload());
      cv_.notify_all();
    });
    websocketpp::lib::error_code ec;
    Client::connection_ptr con =
        client_.get_connection("ws://127.0.0.1:" + std::to_string(port) + path, ec);
    if (ec) {
      state_ = -1;
      return;
    }
    for (const auto& [k, v] : headers) con->append_header(k, v);
    client_.connect(con);
    thread_ = std::thread([this] { client_.run(); });
  }
  ~WsClient() {
    client_.stop();
    if (thread_.joinable()) thread_.join();
  }
  // 1 open, -1 refused, -2 closed; waits up to 10 s for a first answer.
  int WaitOpen() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::seconds(10), [this] { return state_ != 0; });
    return state_;
  }
  // Waits until at least n messages or the timeout; returns what arrived.
  std::vector<std::string> WaitMessages(size_t n, double seconds = 30) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                 [&] { return messages_.size() >= n || state_ < 0; });
    return messages_;
  }

 private:
  void Signal(int s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ == 0 || s == -2) state_ = s;
    cv_.notify_all();
  }
  Client client_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::string> messages_;
  int state_ = 0;
};

// An API error: this status, this error_code and a message in words.
inline void ExpectError(const TestServer::Reply& r, int status, const std::string& code) {
  EXPECT_EQ(r.status, status) << r.raw;
  EXPECT_TRUE(r.body.is_object()) << r.raw;
  if (!r.body.is_object()) return;
  EXPECT_EQ(r.body.value("error_code", ""), code) << r.raw;
  EXPECT_FALSE(r.body.value("message", "").empty()) << r.raw;
}

}  // namespace testing
}  // namespace lakewatch
