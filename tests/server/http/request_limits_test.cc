// A request's head and body are held to deadlines and sizes at the socket, before httplib
// parses them (GuardedServer): a trickled head is a 408, too many or too large headers a
// 431, an endless request line a 414, a trickled body a 408; the server answers the others
// meanwhile, and a connection's pipelined requests are all answered.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "http/connection_pool.h"
#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using Clock = std::chrono::steady_clock;
using testing::TestServer;

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  return fd;
}

// Everything the server sends until it closes (or 10 s pass).
std::string ReadAll(int fd) {
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string answer;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) answer.append(buf, n);
  return answer;
}

int StatusOf(const std::string& answer) {
  return answer.size() >= 12 ? std::stoi(answer.substr(9, 3)) : -1;
}

// Sends `head` a piece at a time, every `pause`, until the server answers or closes;
// the answer and how long it took.
std::pair<std::string, double> Trickle(int port, const std::string& first, const std::string& piece,
                                       std::chrono::milliseconds pause) {
  const int fd = Connect(port);
  const Clock::time_point start = Clock::now();
  ::send(fd, first.data(), first.size(), MSG_NOSIGNAL);
  std::string answer;
  while (Clock::now() - start < std::chrono::seconds(20)) {
    if (::send(fd, piece.data(), piece.size(), MSG_NOSIGNAL) < 0) break;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n == 0) break;
    if (n > 0) {
      answer.append(buf, n);
      break;
    }
    std::this_thread::sleep_for(pause);
  }
  answer += ReadAll(fd);
  ::close(fd);
  return {answer, std::chrono::duration<double>(Clock::now() - start).count()};
}

TEST(RequestLimits, ATrickledHeadOrBodyIsA408AtItsDeadline) {
  ServerOptions o;
  o.request_limits.head_deadline = std::chrono::milliseconds(1000);
  o.request_limits.body_deadline = std::chrono::milliseconds(1000);
  TestServer s("head_deadline", o);
  const int port = s.server->port();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  // One header line every 100 ms: each byte comes well within the read timeout (5 s), the
  // whole head never does.
  auto [head, head_s] = Trickle(port, "GET /healthz HTTP/1.1\r\n" + host, "X-Slow: 1\r\n",
                                std::chrono::milliseconds(100));
  EXPECT_EQ(StatusOf(head), 408) << head;
  EXPECT_NE(head.find("\"error_code\":\"request_timeout\""), std::string::npos) << head;
  EXPECT_NE(head.find("line and headers did not arrive within 1 s"), std::string::npos) << head;
  EXPECT_GE(head_s, 0.9);
  EXPECT_LT(head_s, 3.0);
  // A body promised in full, sent a byte every 100 ms.
  auto [body, body_s] = Trickle(port,
                                "POST /api/v1/missions HTTP/1.1\r\n" + host +
                                    "Content-Type: application/json\r\nContent-Length: 500\r\n\r\n",
                                " ", std::chrono::milliseconds(100));
  EXPECT_EQ(StatusOf(body), 408) << body;
  EXPECT_NE(body.find("body did not arrive within 1 s"), std::string::npos) << body;
  EXPECT_LT(body_s, 3.0);
  EXPECT_EQ(s.Get("/healthz").status, 200);
}

TEST(RequestLimits, TooManyOrTooLargeHeadersAre431AndALongRequestLineIs414) {
  TestServer s("head_limits");
  const int port = s.server->port();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  auto request = [&](size_t fields, size_t field_bytes) {
    std::string r = "GET /healthz HTTP/1.1\r\n" + host + "Connection: close\r\n";
    for (size_t k = 2; k < fields; ++k)
      r += "X-F" + std::to_string(k) + ": " + std::string(field_bytes, 'v') + "\r\n";
    return r + "\r\n";
  };
  // 100 fields (Host and Connection among them) is the most; 101 is one too many.
  EXPECT_EQ(s.RawRequest(request(100, 10)), 200);
  const std::string refused_answer = [&] {
    const int fd = Connect(port);
    const std::string r = request(101, 10);
    ::send(fd, r.data(), r.size(), MSG_NOSIGNAL);
    std::string a = ReadAll(fd);
    ::close(fd);
    return a;
  }();
  EXPECT_EQ(StatusOf(refused_answer), 431) << refused_answer;
  EXPECT_NE(refused_answer.find("100 header fields at most"), std::string::npos) << refused_answer;
  // A million header lines (about 10 MB) are refused after the 101st, not read into memory.
  {
    const int fd = Connect(port);
    const std::string start = "GET /healthz HTTP/1.1\r\n" + host;
    ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
    std::string lines;
    for (int k = 0; k < 10000; ++k) lines += "X-M: 1\r\n";
    int sent_batches = 0;
    while (sent_batches < 125 && ::send(fd, lines.data(), lines.size(), MSG_NOSIGNAL) > 0)
      ++sent_batches;
    EXPECT_LT(sent_batches, 125) << "the server read a million header lines";
    EXPECT_EQ(StatusOf(ReadAll(fd)), 431);
    ::close(fd);
  }
  // 64 KiB of head at most: few fields, each large.
  EXPECT_EQ(s.RawRequest(request(8, 6000)), 200);
  EXPECT_EQ(s.RawRequest(request(20, 6000)), 431);
  EXPECT_EQ(s.RawRequest("GET /" + std::string(70000, 'a') + " HTTP/1.1\r\n" + host + "\r\n"), 414);
  EXPECT_EQ(s.Get("/healthz").status, 200);
}

TEST(RequestLimits, PipelinedRequestsOnOneConnectionAreAllAnswered) {
  TestServer s("pipelined");
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  const std::string one = "GET /healthz HTTP/1.1\r\n" + host + "\r\n";
  const std::string last = "GET /api/v1/maps HTTP/1.1\r\n" + host + "Connection: close\r\n\r\n";
  const int fd = Connect(s.server->port());
  const std::string all = one + one + last;
  ::send(fd, all.data(), all.size(), MSG_NOSIGNAL);
  const std::string answer = ReadAll(fd);
  ::close(fd);
  size_t answers = 0;
  for (size_t at = answer.find("HTTP/1.1 200 OK"); at != std::string::npos;
       at = answer.find("HTTP/1.1 200 OK", at + 1))
    ++answers;
  EXPECT_EQ(answers, 3u) << answer.substr(0, 600);
  EXPECT_NE(answer.find("ypacarai"), std::string::npos);
}

// `curl -XPOST URL` sends neither Content-Length nor Transfer-Encoding: the body is empty
// (RFC 9112 §6.3), so the route answers at once and the next request on the connection is
// read as one. Before, the body was read to the connection's end: a 400 and no second answer.
TEST(RequestLimits, APostWithoutALengthHasAnEmptyBodyAndTheConnectionGoesOn) {
  TestServer s("post-no-length");
  const TestServer::Reply created = s.Post("/api/v1/missions", {{"planner", "random"}});
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string id = created.body["id"];
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  const std::string step = "POST /api/v1/missions/" + id + "/step HTTP/1.1\r\n" + host + "\r\n";
  const std::string last = "GET /healthz HTTP/1.1\r\n" + host + "Connection: close\r\n\r\n";
  const auto start = std::chrono::steady_clock::now();
  const int fd = Connect(s.server->port());
  const std::string both = step + last;
  ::send(fd, both.data(), both.size(), MSG_NOSIGNAL);
  const std::string answer = ReadAll(fd);
  ::close(fd);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(answer.rfind("HTTP/1.1 200 OK", 0), 0u) << answer.substr(0, 600);
  EXPECT_NE(answer.find("HTTP/1.1 200 OK", 10), std::string::npos) << answer.substr(0, 900);
  EXPECT_LT(seconds, 3.0);  // not held to the body deadline
  EXPECT_EQ(s.Get("/api/v1/missions/" + id).body.value("t", -1), 1);
}

// One framing of every request: a body hidden in a GET, a second Content-Length, a list in
// one, both framings, a foreign Host, an unknown method or a line that does not end in CRLF
// are refused, and the connection is closed after the answer: the request smuggled behind
// them is never run.
TEST(RequestLimits, ASmuggledRequestBehindABadFramingIsNeverRun) {
  TestServer s("smuggling");
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  const std::string hidden = "POST /api/v1/missions HTTP/1.1\r\n" + host +
                             "Content-Type: application/json\r\nContent-Length: 2\r\n\r\n{}";
  auto sent = [&](const std::string& bytes) {
    const int fd = Connect(s.server->port());
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    const std::string answer = ReadAll(fd);
    ::close(fd);
    return answer;
  };
  const std::string size = std::to_string(hidden.size());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"a GET's body",
       "GET /api/v1/version HTTP/1.1\r\n" + host + "Content-Length: " + size + "\r\n\r\n" + hidden},
      {"an OPTIONS body",
       "OPTIONS / HTTP/1.1\r\n" + host + "Content-Length: " + size + "\r\n\r\n" + hidden},
      {"two lengths", "POST /api/v1/missions HTTP/1.1\r\n" + host +
                          "Content-Length: 2\r\nContent-Length: " +
                          std::to_string(2 + hidden.size()) + "\r\n\r\n{}" + hidden},
      {"a list of lengths", "POST /api/v1/missions HTTP/1.1\r\n" + host + "Content-Length: 2, " +
                                std::to_string(2 + hidden.size()) + "\r\n\r\n{}" + hidden},
      {"both framings", "POST /api/v1/missions HTTP/1.1\r\n" + host +
                            "Content-Length: 2\r\nTransfer-Encoding: chunked\r\n\r\n{}" + hidden},
      {"a foreign Host", "GET /healthz HTTP/1.1\r\nHost: example.com\r\n\r\n" + hidden},
      {"an unknown method",
       "BREW /pot HTTP/1.1\r\n" + host + "Content-Length: " + size + "\r\n\r\n" + hidden},
      // A proxy that ends lines at LF alone reads one request where a strict parser reads two.
      {"a bare LF",
       "GET /api/v1/version HTTP/1.1\n" + host + "Content-Length: " + size + "\r\n\r\n" + hidden},
      {"a bare CR", "GET /api/v1/version HTTP/1.1\r\n" + host + "X-A: 1\rContent-Length: " + size +
                        "\r\n\r\n" + hidden},
  };
  for (const auto& [what, bytes] : cases) {
    const std::string answer = sent(bytes);
    EXPECT_TRUE(StatusOf(answer) == 400 || StatusOf(answer) == 403 || StatusOf(answer) == 405)
        << what << ": " << answer.substr(0, 300);
    EXPECT_EQ(answer.find("HTTP/1.1", 10), std::string::npos)
        << what << ": a second answer: " << answer.substr(0, 600);
  }
  EXPECT_EQ(s.Get("/api/v1/missions").body["total"], 0);  // the hidden POST never ran
  // A list of ranges is not served as that many copies: the whole answer, once.
  const std::string ranged = sent("GET /api/v1/openapi.json HTTP/1.1\r\n" + host +
                                  "Range: bytes=0-,0-,0-,0-\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(ranged), 200) << ranged.substr(0, 300);
  EXPECT_EQ(ranged.find("multipart/byteranges"), std::string::npos);
}

// A chunk line that never ends (a size, then an extension of megabytes and no CRLF) is cut
// at the body's wire limit with a 413 at once, not held to the body's deadline in memory.
TEST(RequestLimits, AChunkLineThatNeverEndsIsA413AtOnce) {
  TestServer s("chunk_line");
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  const int fd = Connect(s.server->port());
  const std::string head =
      "POST /api/v1/missions HTTP/1.1\r\n" + host +
      "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n2;ext=";
  const auto start = Clock::now();
  ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  const std::string piece(64 * 1024, 'a');
  for (int k = 0; k < 64; ++k)  // 4 MiB of extension
    if (::send(fd, piece.data(), piece.size(), MSG_NOSIGNAL) < 0) break;
  const std::string answer = ReadAll(fd);
  ::close(fd);
  EXPECT_EQ(StatusOf(answer), 413) << answer.substr(0, 300);
  EXPECT_NE(answer.find("on the wire"), std::string::npos) << answer.substr(0, 300);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
}

TEST(RequestLimits, BytesServedInProcessAnswerAsOverTheSocket) {
  TestServer s("in_process");
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  const std::string answer =
      s.server->ServeBytes("GET /healthz HTTP/1.1\r\n" + host + "\r\nGET /nowhere HTTP/1.1\r\n" +
                           host + "Connection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(answer), 200) << answer;
  EXPECT_NE(answer.find("{\"status\":\"ok\"}"), std::string::npos) << answer;
  EXPECT_NE(answer.find("HTTP/1.1 404"), std::string::npos) << answer;
  EXPECT_EQ(StatusOf(s.server->ServeBytes("GET\r\n\r\n")), 400);
  EXPECT_EQ(StatusOf(s.server->ServeBytes("BREW /pot HTTP/1.1\r\n" + host + "\r\n")), 405);
  std::string many = "GET /healthz HTTP/1.1\r\n" + host;
  for (int k = 0; k < 200; ++k) many += "X-M: 1\r\n";
  EXPECT_EQ(StatusOf(s.server->ServeBytes(many + "\r\n")), 431);
  EXPECT_EQ(s.server->ServeBytes(""), "");
}

// A burst of 20 connections at once gets 20 threads; once they have been idle for the
// retirement time, all but the kept ones end, and the pool serves on.
TEST(RequestLimits, ThePoolRetiresIdleThreadsAfterABurst) {
  ConnectionPool pool(64, std::chrono::milliseconds(200), 2);
  std::atomic<int> served{0};
  for (int k = 0; k < 20; ++k)
    pool.enqueue([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      ++served;
    });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(pool.threads(), 20u);
  const Clock::time_point until = Clock::now() + std::chrono::seconds(10);
  while (pool.threads() > 2 && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(pool.threads(), 2u);
  EXPECT_EQ(served, 20);
  pool.enqueue([&] { ++served; });
  pool.shutdown();
  EXPECT_EQ(served, 21);
}

// The resident bytes of the mapping of this process that holds `address`, from smaps.
size_t ResidentKbOfMappingAt(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const auto at = reinterpret_cast<uintptr_t>(address);
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    unsigned long from = 0, to = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &from, &to) == 2 && line.find(':') > 8) {
      inside = at >= from && at < to;
      continue;
    }
    if (inside && line.rfind("Rss:", 0) == 0) return std::stoul(line.substr(4));
  }
  return 0;
}

// Touches `depth` KiB of this thread's stack, a KiB a frame.
__attribute__((noinline)) int GoDeep(int depth) {
  volatile char frame[1024];
  frame[0] = static_cast<char>(depth);
  frame[1023] = frame[0];
  return depth <= 1 ? frame[1023] : GoDeep(depth - 1) + frame[0] - frame[1023];
}

// A connection that took its thread 2 MB deep leaves no such stack behind once it is served.
TEST(RequestLimits, AWorkerGivesBackTheStackADeepConnectionTouched) {
  ConnectionPool pool(4, std::chrono::seconds(60), 4);
  std::atomic<const void*> stack{nullptr};
  std::atomic<size_t> deep_kb{0};
  pool.enqueue([&] {
    volatile char marker = 0;
    stack = const_cast<const char*>(&marker);
    GoDeep(2048);
    deep_kb = ResidentKbOfMappingAt(stack);
  });
  const Clock::time_point until = Clock::now() + std::chrono::seconds(10);
  while (deep_kb == 0 && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // back to waiting
  const size_t idle_kb = ResidentKbOfMappingAt(stack);
  EXPECT_GE(deep_kb, 2048u);
  EXPECT_LT(idle_kb, 512u) << "the stack kept " << idle_kb << " KB after going " << deep_kb
                           << " KB deep";
  pool.shutdown();
}

}  // namespace
}  // namespace lakewatch
