#include "http/ws_hub.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <type_traits>
#include <websocketpp/config/asio.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace lakewatch {

using websocketpp::connection_hdl;

struct WsHub::Impl {
  virtual ~Impl() = default;
  virtual Status Start(const WsHubOptions& options) = 0;
  virtual void Stop() = 0;
  virtual int port() const = 0;
  virtual int subscribers(const std::string& topic) const = 0;
  virtual void Publish(const std::string& topic, const std::string& payload) = 0;
};

namespace {

using TlsContext = asio::ssl::context;

// Plain ws: nothing to set up; wss: one TLS context (certificate and key read once, at the
// start, so that a bad file is refused in words before the port opens) for every connection.
void UseTls(websocketpp::server<websocketpp::config::asio>&, const std::shared_ptr<TlsContext>&) {}
void UseTls(websocketpp::server<websocketpp::config::asio_tls>& server,
            const std::shared_ptr<TlsContext>& context) {
  server.set_tls_init_handler([context](connection_hdl) { return context; });
}

Result<std::shared_ptr<TlsContext>> MakeTlsContext(const WsHubOptions& o) {
  try {
    auto context = std::make_shared<TlsContext>(TlsContext::tls_server);
    context->set_options(TlsContext::default_workarounds | TlsContext::no_sslv2 |
                         TlsContext::no_sslv3 | TlsContext::no_tlsv1 | TlsContext::no_tlsv1_1);
    context->use_certificate_chain_file(o.tls_cert);
    context->use_private_key_file(o.tls_key, TlsContext::pem);
    return context;
  } catch (const std::exception& e) {
    return Status::InvalidArgument("websocket: TLS certificate " + o.tls_cert + " or key " +
                                   o.tls_key + ": " + e.what());
  }
}

template <class Config>
struct Hub : WsHub::Impl {
  using WsServer = websocketpp::server<Config>;
  WsServer server;
  WsHubOptions options;
  std::thread thread;
  mutable std::mutex mutex;
  std::map<std::string, std::set<connection_hdl, std::owner_less<connection_hdl>>> topics;
  std::map<connection_hdl, std::string, std::owner_less<connection_hdl>> topic_of;
  int port_ = 0;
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

  Status Start(const WsHubOptions& start_options) override;
  void Stop() override;
  int port() const override { return port_; }
  int subscribers(const std::string& topic) const override;
  void Publish(const std::string& topic, const std::string& payload) override;
};

template <class Config>
Status Hub<Config>::Start(const WsHubOptions& start_options) {
  Hub& m = *this;
  m.options = start_options;
  // websocketpp's and asio's error categories are function-local statics, made on first use
  // and destroyed at exit in the reverse order: one first made by a connection's error would
  // be gone before a hub stopped by an atexit handler registered after Start (the fuzz
  // replay's), whose accept loop then compares against it. Made now, they outlive it.
  websocketpp::error::get_category();
  websocketpp::processor::error::get_processor_category();
  websocketpp::transport::error::get_category();
  websocketpp::transport::asio::error::get_category();
  websocketpp::transport::asio::socket::get_socket_category();
  asio::error::get_misc_category();
  asio::error::get_netdb_category();
  asio::error::get_addrinfo_category();
  constexpr bool kSecure = std::is_same_v<Config, websocketpp::config::asio_tls>;
  if (options.tls_cert.empty() == kSecure)
    return Status::InvalidArgument(kSecure ? "websocket: a TLS hub needs a certificate and key"
                                           : "websocket: this hub was made without TLS");
  std::shared_ptr<TlsContext> tls;
  if (!options.tls_cert.empty()) {
    Result<std::shared_ptr<TlsContext>> context = MakeTlsContext(options);
    if (!context.ok()) return context.status();
    tls = context.take();
  }
  try {
    UseTls(m.server, tls);
    m.server.clear_access_channels(websocketpp::log::alevel::all);
    m.server.clear_error_channels(websocketpp::log::elevel::all);
    m.server.init_asio();
    m.server.set_reuse_addr(true);
    // Subscribers only listen: a message from one (its fragments held until it ends) is
    // capped at 64 KiB, beyond which its connection is closed (1009), instead of
    // websocketpp's 32 MB a connection with no bound across them.
    m.server.set_max_message_size(64 * 1024);
    m.server.set_validate_handler([this](connection_hdl hdl) {
      Hub& s = *this;
      typename WsServer::connection_ptr con = s.server.get_con_from_hdl(hdl);
      if (s.options.allowed && !s.options.allowed([&con](const std::string& name) {
            return con->get_request_header(name);
          })) {
        con->set_status(websocketpp::http::status_code::forbidden);
        return false;
      }
      const std::string topic = Hub::TopicOf(con->get_resource());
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
      Hub& s = *this;
      typename WsServer::connection_ptr con = s.server.get_con_from_hdl(hdl);
      const std::string topic = Hub::TopicOf(con->get_resource());
      const size_t question = con->get_resource().find('?');
      const std::string query =
          question == std::string::npos ? "" : con->get_resource().substr(question + 1);
      auto send = [this, hdl](const std::string& payload) {
        websocketpp::lib::error_code ec;
        this->server.send(hdl, payload, websocketpp::frame::opcode::text, ec);
      };
      // Runs on the task thread, later: a subscriber that closed meanwhile (its close handler
      // has run) is not subscribed, or its entry would never be erased and its handle would
      // keep the connection's memory (one allocation with the handle's control block).
      auto subscribe = [this, hdl, topic]() {
        std::lock_guard<std::mutex> lock(this->mutex);
        websocketpp::lib::error_code ec;
        typename WsServer::connection_ptr open = this->server.get_con_from_hdl(hdl, ec);
        if (ec || !open || open->get_state() != websocketpp::session::state::open) return;
        this->topics[topic].insert(hdl);
        this->topic_of[hdl] = topic;
      };
      std::lock_guard<std::mutex> lock(s.tasks_mutex);
      s.tasks.push_back([this, hdl, topic, query, send, subscribe] {
        std::string why;
        try {
          const Status st = this->options.on_subscribe(topic, query, send, subscribe);
          if (!st.ok()) why = st.message();
        } catch (const std::exception& e) {
          why = e.what();
        }
        if (!why.empty()) {
          websocketpp::lib::error_code ec;
          this->server.close(hdl, websocketpp::close::status::policy_violation, why, ec);
        }
      });
      s.tasks_ready.notify_one();
    });
    m.server.set_close_handler([this](connection_hdl hdl) {
      std::lock_guard<std::mutex> lock(this->mutex);
      auto it = this->topic_of.find(hdl);
      if (it == this->topic_of.end()) return;
      this->topics[it->second].erase(hdl);
      if (this->topics[it->second].empty()) this->topics.erase(it->second);
      this->topic_of.erase(it);
    });
    // make_address takes numbers only: "localhost" is the loopback address by name.
    const std::string address = options.host == "localhost" ? "127.0.0.1" : options.host;
    asio::ip::tcp::endpoint endpoint(asio::ip::make_address(address),
                                     static_cast<unsigned short>(options.port));
    m.server.listen(endpoint);
    m.server.start_accept();
    asio::error_code ec;
    m.port_ = m.server.get_local_endpoint(ec).port();
    if (ec) return Status::InvalidArgument("websocket: " + ec.message());
  } catch (const std::exception& e) {
    return Status::Unavailable("websocket: cannot listen on " + options.host + ":" +
                               std::to_string(options.port) + ": " + e.what());
  }
  m.running = true;
  m.worker = std::thread([this] {
    Hub& s = *this;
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
      this->server.run();
    } catch (const std::exception&) {
    }
  });
  return Status::Ok();
}

template <class Config>
void Hub<Config>::Stop() {
  Hub& m = *this;
  if (!m.running) return;
  m.running = false;
  // The acceptor and the connections are the asio thread's: closed from this thread, they
  // raced an accept completing there (websocketpp then restarted accepting on a closed
  // acceptor and crashed). Closed on that thread, in turn with its handlers.
  auto close_all = [&m] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    std::lock_guard<std::mutex> lock(m.mutex);
    for (auto& [hdl, topic] : m.topic_of)
      m.server.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
  };
  auto closed = std::make_shared<std::promise<void>>();
  std::future<void> done = closed->get_future();
  asio::post(m.server.get_io_service(), [close_all, closed] {
    close_all();
    closed->set_value();
  });
  if (done.wait_for(std::chrono::seconds(10)) != std::future_status::ready)
    close_all();  // the asio thread is stuck: close from here rather than never
  {
    std::lock_guard<std::mutex> lock(m.tasks_mutex);
    m.stopping = true;
  }
  m.tasks_ready.notify_all();
  if (m.worker.joinable()) m.worker.join();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

template <class Config>
int Hub<Config>::subscribers(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex);
  auto it = topics.find(topic);
  return it == topics.end() ? 0 : static_cast<int>(it->second.size());
}

template <class Config>
void Hub<Config>::Publish(const std::string& topic, const std::string& payload) {
  Hub& m = *this;
  std::lock_guard<std::mutex> lock(m.mutex);
  auto it = m.topics.find(topic);
  if (it == m.topics.end()) return;
  // One message, framed once (server frames are not masked), queued on every connection.
  typename WsServer::message_ptr message;
  for (const connection_hdl& hdl : it->second) {
    websocketpp::lib::error_code ec;
    typename WsServer::connection_ptr con = m.server.get_con_from_hdl(hdl, ec);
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

}  // namespace

WsHub::WsHub(bool tls) {
  if (tls)
    impl_ = std::make_unique<Hub<websocketpp::config::asio_tls>>();
  else
    impl_ = std::make_unique<Hub<websocketpp::config::asio>>();
}

WsHub::~WsHub() { Stop(); }

Status WsHub::Start(const WsHubOptions& options) { return impl_->Start(options); }

void WsHub::Stop() { impl_->Stop(); }

int WsHub::port() const { return impl_->port(); }

int WsHub::subscribers(const std::string& topic) const { return impl_->subscribers(topic); }

void WsHub::Publish(const std::string& topic, const std::string& payload) {
  impl_->Publish(topic, payload);
}

}  // namespace lakewatch
