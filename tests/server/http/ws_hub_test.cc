#include "http/ws_hub.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace lakewatch {
namespace {

// Resident memory of this process, in bytes.
double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

// A subscriber that upgrades and then never reads a byte, with a small receive window.
int SubscribeAndNeverRead(int port, const std::string& topic) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int window = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &window, sizeof window);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return -1;
  const std::string upgrade = "GET /" + topic +
                              " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                              "Sec-WebSocket-Version: 13\r\n\r\n";
  ::send(fd, upgrade.data(), upgrade.size(), 0);
  std::string answer;
  char c;
  while (answer.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) answer += c;
  return answer.rfind("HTTP/1.1 101", 0) == 0 ? fd : -1;
}

// A hub with one topic, "t", that anyone may subscribe to; 1 MiB of backlog a subscriber.
WsHubOptions OneTopicWithA1MiBBacklog() {
  WsHubOptions options;
  options.exists = [](const std::string& topic) { return topic == "t"; };
  options.on_subscribe = [](const std::string&, const std::string&,
                            const std::function<void(const std::string&)>&,
                            const std::function<void()>& subscribe) {
    subscribe();
    return Status::Ok();
  };
  options.max_backlog_bytes = size_t{1} << 20;
  return options;
}

template <typename Condition>
bool WaitFor(Condition done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// 200 messages of 256 KiB (50 MiB) to a subscriber that never reads: past its 1 MiB
// backlog it is closed, and the server does not keep the 50 MiB.
TEST(WsHub, ASubscriberThatNeverReadsIsClosedAndTheServerStaysSmall) {
  WsHub hub;
  const WsHubOptions options = OneTopicWithA1MiBBacklog();
  ASSERT_TRUE(hub.Start(options).ok());
  const int fd = SubscribeAndNeverRead(hub.port(), "t");
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(WaitFor([&] { return hub.subscribers("t") == 1; }, 5));
  const double before = ResidentBytes();
  const std::string payload(256 * 1024, 'x');
  for (int k = 0; k < 200; ++k) hub.Publish("t", payload);
  const double grown = ResidentBytes() - before;
  EXPECT_LT(grown, 20.0 * (1 << 20)) << "resident memory grew by " << grown / (1 << 20) << " MiB";
  // The close handshake cannot complete (the client reads nothing): it ends at its timeout.
  EXPECT_TRUE(WaitFor([&] { return hub.subscribers("t") == 0; }, 15))
      << "the slow subscriber is still subscribed";
  ::close(fd);
  hub.Stop();
}

// A subscriber that sends a fragmented message and never ends it is closed once the message
// passes 64 KiB (close code 1009), however many fragments it sends; a hundred of them (2 MiB sent
// each) cost the server under 64 MiB.
TEST(WsHub, ANeverEndingFragmentedMessageIsCutAt64KiB) {
  WsHub hub;
  ASSERT_TRUE(hub.Start(OneTopicWithA1MiBBacklog()).ok());
  const double before = ResidentBytes();
  std::vector<int> fds;
  for (int k = 0; k < 100; ++k) {
    const int fd = SubscribeAndNeverRead(hub.port(), "t");
    ASSERT_GE(fd, 0);
    // Masked frames (a zero mask: the payload as it is) of 16 KiB: a text frame without
    // FIN, then continuations without FIN, 2 MiB in all.
    const std::string payload(16 * 1024, 'x');
    for (int f = 0; f < 128; ++f) {
      std::string frame;
      frame.push_back(static_cast<char>(f == 0 ? 0x01 : 0x00));
      frame.push_back(static_cast<char>(0x80 | 126));
      frame.push_back(static_cast<char>(payload.size() >> 8));
      frame.push_back(static_cast<char>(payload.size() & 0xff));
      frame.append(4, '\0');
      frame += payload;
      if (::send(fd, frame.data(), frame.size(), MSG_NOSIGNAL) < 0) break;  // closed: good
    }
    fds.push_back(fd);
  }
  // Each gets a close frame with 1009 (message too big), or its connection is simply ended.
  for (const int fd : fds) {
    timeval tv{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    unsigned char head[4] = {0, 0, 0, 0};
    const ssize_t n = ::recv(fd, head, sizeof head, MSG_WAITALL);
    if (n == 4) {
      EXPECT_EQ(head[0] & 0x0f, 0x8) << "not a close frame";
      EXPECT_EQ((head[2] << 8) | head[3], 1009);
    } else {
      // Ended (0, or a reset) is fine; still open after 5 s (a timeout) is not.
      EXPECT_TRUE(n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK))
          << "neither a close frame nor the connection's end within 5 s";
    }
    ::close(fd);
  }
#if defined(__SANITIZE_ADDRESS__)
  constexpr double kQuarantine = 256.0 * (1 << 20);  // freed memory AddressSanitizer holds
#else
  constexpr double kQuarantine = 0.0;
#endif
  const double grown = ResidentBytes() - before;
  std::printf("100 never-ending fragmented messages: +%.1f MiB\n", grown / (1 << 20));
  EXPECT_LT(grown, 64.0 * (1 << 20) + kQuarantine);
  hub.Stop();
}

// A subscriber that closes before the hub subscribes it (its backlog still being read) is
// not subscribed afterwards: no topic keeps an entry, or a handle, of a connection that has
// gone (a fragmenting subscriber cut at 64 KiB can be gone that fast).
TEST(WsHub, ASubscriberGoneBeforeItIsSubscribedLeavesNoEntry) {
  WsHubOptions options = OneTopicWithA1MiBBacklog();
  options.on_subscribe = [](const std::string&, const std::string&,
                            const std::function<void(const std::string&)>&,
                            const std::function<void()>& subscribe) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a long backlog
    subscribe();
    return Status::Ok();
  };
  WsHub hub;
  ASSERT_TRUE(hub.Start(options).ok());
  for (int k = 0; k < 3; ++k) {
    const int fd = SubscribeAndNeverRead(hub.port(), "t");
    ASSERT_GE(fd, 0);
    ::close(fd);  // gone while the hub reads its backlog
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // every subscribe has run
  EXPECT_EQ(hub.subscribers("t"), 0);
  // One that stays is subscribed as before.
  const int stays = SubscribeAndNeverRead(hub.port(), "t");
  ASSERT_GE(stays, 0);
  EXPECT_TRUE(WaitFor([&] { return hub.subscribers("t") == 1; }, 5.0));
  ::close(stays);
  hub.Stop();
}

// A minute of steady publishing (64 KiB every 50 ms: 77 MiB in all) while a new subscriber
// that never reads arrives every 5 s: each is closed, and resident memory after the first
// 10 s stays within 16 MiB to the end.
TEST(WsHub, NonReadingSubscribersOverAMinuteLeaveMemoryFlat) {
  WsHub hub;
  const WsHubOptions options = OneTopicWithA1MiBBacklog();
  ASSERT_TRUE(hub.Start(options).ok());
  const std::string payload(64 * 1024, 'x');
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::vector<int> stalled;
  double warm = 0.0, peak_after_warm = 0.0;
  for (int k = 0; elapsed() < 60.0; ++k) {
    if (k % 100 == 0) {
      const int fd = SubscribeAndNeverRead(hub.port(), "t");
      ASSERT_GE(fd, 0);
      stalled.push_back(fd);
    }
    hub.Publish("t", payload);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (warm == 0.0 && elapsed() >= 10.0) warm = ResidentBytes();
    if (warm > 0.0) peak_after_warm = std::max(peak_after_warm, ResidentBytes());
  }
  EXPECT_GE(stalled.size(), 11u);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer holds freed memory in its quarantine (256 MiB by default) before it is
  // reused: there resident memory measures the quarantine as well as the hub.
  constexpr double kQuarantine = 256.0 * (1 << 20);
#else
  constexpr double kQuarantine = 0.0;
#endif
  EXPECT_LT(peak_after_warm - warm, 16.0 * (1 << 20) + kQuarantine)
      << "resident memory grew by " << (peak_after_warm - warm) / (1 << 20)
      << " MiB over the last 50 s";
  // Each was let go (at most the newest two are still within their backlog or close).
  EXPECT_LE(hub.subscribers("t"), 2);
  for (int fd : stalled) ::close(fd);
  hub.Stop();
}

}  // namespace
}  // namespace lakewatch
