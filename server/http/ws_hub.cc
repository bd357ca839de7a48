#include "http/ws_hub.h"

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace lakewatch {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using websocketpp::connection_hdl;

struct WsHub::Impl {
  WsServer server;
  WsHubOptions options;
  std::thread thread;
  mutable std::mutex mutex;
  std::map<std::string, std::set<connection_hdl, std::owner_less<connection_hdl>>> topics;
  std::map<connection_hdl, std::string, std::owner_less<connection_hdl>> topic_of;
  int port = 0;
  bool running = false;
  // Subscriptions are served on this thread, not the socket thread: a subscriber's
  // backlog may need a mission rebuilt (a simulation) first.
  std::thread worker;
  std::mutex tasks_mutex;
  std::condition_variable tasks_ready;
  std::deque<std::function<void()>> tasks;
  bool stopping = false;

  static std::string TopicOf(const std::string& resource) {
    // "/missions/<id>" or "/jobs/<id>" (a query string is ignored).
    std::string path = resource.substr(0, resource.find('?'));
    if (path.size() > 1 && path[0] == '/') path = path.substr(1);
    return path;
  }
};

WsHub::WsHub() : impl_(std::make_unique<Impl>()) {}

WsHub::~WsHub() { Stop(); }

Status WsHub::Start(const WsHubOptions& options) {
  Impl& m = *impl_;
  m.options = options;
  try {
    m.server.clear_access_channels(websocketpp::log::alevel::all);
    m.server.clear_error_channels(websocketpp::log::elevel::all);
    m.server.init_asio();
    m.server.set_reuse_addr(true);
    m.server.set_validate_handler([this](connection_hdl hdl) {
      Impl& s = *impl_;
      WsServer::connection_ptr con = s.server.get_con_from_hdl(hdl);
      const std::string protocols = con->get_request_header("Sec-WebSocket-Protocol");
      if (s.options.allowed &&
          !s.options.allowed(con->get_request_header("Host"), con->get_request_header("Origin"),
                             con->get_request_header("Authorization"), protocols)) {
        con->set_status(websocketpp::http::status_code::forbidden);
        return false;
      }
      const std::string topic = Impl::TopicOf(con->get_resource());
      if (!s.options.exists || !s.options.exists(topic)) {
        con->set_status(websocketpp::http::status_code::not_found);
        return false;
      }
      // Echo the bearer subprotocol back, as browsers require when they offered one.
      for (const std::string& p : con->get_requested_subprotocols())
        if (p.rfind("bearer.", 0) == 0) {
          con->select_subprotocol(p);
          break;
        }
      return true;
    });
    m.server.set_open_handler([this](connection_hdl hdl) {
      Impl& s = *impl_;
      WsServer::connection_ptr con = s.server.get_con_from_hdl(hdl);
      const std::string topic = Impl::TopicOf(con->get_resource());
      auto send = [this, hdl](const std::string& payload) {
        websocketpp::lib::error_code ec;
        impl_->server.send(hdl, payload, websocketpp::frame::opcode::text, ec);
      };
      auto subscribe = [this, hdl, topic]() {
        std::lock_guard<std::mutex> lock(impl_->mutex);
        impl_->topics[topic].insert(hdl);
        impl_->topic_of[hdl] = topic;
      };
      std::lock_guard<std::mutex> lock(s.tasks_mutex);
      s.tasks.push_back([this, hdl, topic, send, subscribe] {
        try {
          impl_->options.on_subscribe(topic, send, subscribe);
        } catch (const std::exception& e) {
          websocketpp::lib::error_code ec;
          impl_->server.close(hdl, websocketpp::close::status::policy_violation, e.what(), ec);
        }
      });
      s.tasks_ready.notify_one();
    });
    m.server.set_close_handler([this](connection_hdl hdl) {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      auto it = impl_->topic_of.find(hdl);
      if (it == impl_->topic_of.end()) return;
      impl_->topics[it->second].erase(hdl);
      if (impl_->topics[it->second].empty()) impl_->topics.erase(it->second);
      impl_->topic_of.erase(it);
    });
    // make_address takes numbers only: "localhost" is the loopback address by name.
    const std::string address = options.host == "localhost" ? "127.0.0.1" : options.host;
    asio::ip::tcp::endpoint endpoint(asio::ip::make_address(address),
                                     static_cast<unsigned short>(options.port));
    m.server.listen(endpoint);
    m.server.start_accept();
    asio::error_code ec;
    m.port = m.server.get_local_endpoint(ec).port();
    if (ec) return Status::Error("websocket: " + ec.message());
  } catch (const std::exception& e) {
    return Status::Error("websocket: cannot listen on " + options.host + ":" +
                         std::to_string(options.port) + ": " + e.what());
  }
  m.running = true;
  m.worker = std::thread([this] {
    Impl& s = *impl_;
    while (true) {
      std::function<void()> task;
      {
        std::unique_lock<std::mutex> lock(s.tasks_mutex);
        s.tasks_ready.wait(lock, [&] { return s.stopping || !s.tasks.empty(); });
        if (s.stopping) return;
        task = std::move(s.tasks.front());
        s.tasks.pop_front();
      }
      task();
    }
  });
  m.thread = std::thread([this] {
    try {
      impl_->server.run();
    } catch (const std::exception&) {
    }
  });
  return Status::Ok();
}

void WsHub::Stop() {
  Impl& m = *impl_;
  if (!m.running) return;
  m.running = false;
  websocketpp::lib::error_code ec;
  m.server.stop_listening(ec);
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    for (auto& [hdl, topic] : m.topic_of)
      m.server.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
  }
  {
    std::lock_guard<std::mutex> lock(m.tasks_mutex);
    m.stopping = true;
  }
  m.tasks_ready.notify_all();
  if (m.worker.joinable()) m.worker.join();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

int WsHub::port() const { return impl_->port; }

int WsHub::subscribers(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  auto it = impl_->topics.find(topic);
  return it == impl_->topics.end() ? 0 : static_cast<int>(it->second.size());
}

void WsHub::Publish(const std::string& topic, const std::string& payload) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  auto it = m.topics.find(topic);
  if (it == m.topics.end()) return;
  // One message, framed once (server frames are not masked), queued on every connection.
  WsServer::message_ptr message;
  for (const connection_hdl& hdl : it->second) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = m.server.get_con_from_hdl(hdl, ec);
    if (ec || !con) continue;
    if (con->get_buffered_amount() + payload.size() > m.options.max_backlog_bytes) {
      con->close(websocketpp::close::status::try_again_later,
                 "too far behind: reconnect to get the stream again", ec);
      continue;
    }
    if (!message) {
      message = con->get_message(websocketpp::frame::opcode::text, payload.size());
      message->set_payload(payload);
    }
    con->send(message);
  }
}

}  // namespace lakewatch
