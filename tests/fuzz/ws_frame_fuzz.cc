// The WebSocket frame path of the real hub in this process: a subscriber's upgrade, then
// the bytes as the frames it sends (masked or not, fragmented, control frames, lengths of
// any size), while the hub publishes to it. Whatever the frames, the hub answers the next
// subscriber's upgrade with 101 and goes on: no crash, no hang, no unbounded buffer (a
// message is capped at 64 KiB, WsHub.ANeverEndingFragmentedMessageIsCutAt64KiB).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "fuzz/fuzz_target.h"
#include "http/ws_hub.h"

using namespace lakewatch;

namespace {

std::unique_ptr<WsHub> hub;

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  fuzz::Require(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0,
                "the hub takes a connection");
  timeval tv{0, 20 * 1000};  // reads wait 20 ms at most
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

// The upgrade of a subscriber of missions/m: true once the hub answered 101.
bool Upgrade(int fd, int port) {
  const std::string request =
      "GET /missions/m HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
      "Sec-WebSocket-Version: 13\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string answer;
  char buf[4096];
  for (int tries = 0; tries < 100 && answer.find("\r\n\r\n") == std::string::npos; ++tries) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0) break;
    if (n > 0) answer.append(buf, static_cast<size_t>(n));
  }
  return answer.rfind("HTTP/1.1 101", 0) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  hub = std::make_unique<WsHub>();
  WsHubOptions options;
  options.allowed = [](const std::function<std::string(const std::string&)>&) { return true; };
  options.exists = [](const std::string& topic) { return topic == "missions/m"; };
  options.on_subscribe = [](const std::string&, const std::string&,
                            const std::function<void(const std::string&)>& send,
                            const std::function<void()>& subscribe) {
    send(R"({"type":"step","t":0})");
    subscribe();
    return Status::Ok();
  };
  fuzz::Require(hub->Start(options).ok(), "the hub starts");
  std::atexit([] { hub.reset(); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const int port = hub->port();
  const int fd = Connect(port);
  fuzz::Require(Upgrade(fd, port), "the hub upgrades a subscriber");
  ::send(fd, data, size, MSG_NOSIGNAL);
  hub->Publish("missions/m", R"({"type":"step","t":1})");
  char buf[4096];
  while (::recv(fd, buf, sizeof buf, 0) > 0) {
  }
  ::close(fd);
  return 0;
}
