// A field mission's MAVLink link outlives the server: killed with -9, the server opens it
// again on start (the boat hears its heartbeat again, the link has its settings); one that
// cannot be opened is shown with its reason and its settings; DELETE .../link ends it for
// good; a mission that drives boats is not deleted under them. Runs the real binary.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>

#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::Child;
using testing::StartServe;

// A UDP socket on a free loopback port: a boat that only listens.
struct UdpSocket {
  int fd = -1;
  int port = 0;
  explicit UdpSocket(int at_port = 0) {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in at{};
    at.sin_family = AF_INET;
    at.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    at.sin_port = htons(static_cast<uint16_t>(at_port));
    if (::bind(fd, reinterpret_cast<sockaddr*>(&at), sizeof at) != 0) return;
    socklen_t size = sizeof at;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&at), &size);
    port = ntohs(at.sin_port);
  }
  ~UdpSocket() { ::close(fd); }
  // Whether a datagram comes within `seconds`, after dropping what came before.
  bool Hears(double seconds) {
    uint8_t buffer[512];
    while (::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT) > 0) {
    }
    const timeval wait{static_cast<time_t>(seconds),
                       static_cast<suseconds_t>((seconds - static_cast<int>(seconds)) * 1e6)};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    return ::recv(fd, buffer, sizeof buffer, 0) > 0;
  }
};

struct Answer {
  int status = 0;
  json body;
};

Answer Call(int port, const std::string& method, const std::string& path,
            const json& body = json()) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(30, 0);
  httplib::Result r = method == "GET" ? client.Get(path.c_str())
                      : method == "POST"
                          ? client.Post(path.c_str(), body.dump(), "application/json")
                          : client.Delete(path.c_str());
  if (!r) return {};
  return {r->status, json::parse(r->body, nullptr, false)};
}

void Kill(Child& c, int signal) {
  ::kill(c.pid, signal);
  ::waitpid(c.pid, nullptr, 0);
  c.pid = -1;
}

TEST(FieldLinkRestart, ALinkIsOpenedAgainAfterARestartUntilItIsStopped) {
  const std::string dir = testing::FreshDir("link_restart");
  Child server = StartServe(dir);
  ASSERT_GT(server.port, 0) << "server did not start";
  struct Cleanup {
    Child& server;
    std::string dir;
    ~Cleanup() {
      if (server.pid > 0) Kill(server, SIGKILL);
      std::filesystem::remove_all(dir);
      std::filesystem::remove(dir + ".out");
    }
  } cleanup{server, dir};
  Answer made = Call(server.port, "POST", "/api/v1/missions",
                     {{"mode", "field"},
                      {"planner", "lawnmower"},
                      {"budget", 20},
                      {"vehicles",
                       {{{"name", "alpha"}, {"sd", 0.01}, {"start", {{"cell", {46, 28}}}}},
                        {{"name", "bravo"}, {"sd", 0.05}, {"start", {{"cell", {46, 31}}}}}}}});
  ASSERT_EQ(made.status, 201) << made.body.dump();
  const std::string mission = "/api/v1/missions/" + made.body["id"].get<std::string>();
  // alpha is sent to (Lakewatch speaks first, so the boat hears it); Lakewatch listens for bravo.
  UdpSocket alpha;
  ASSERT_GT(alpha.port, 0);
  int bravo_port = 0;
  {
    UdpSocket probe;  // a free port, given back for the server to listen on
    bravo_port = probe.port;
  }
  const json settings = {
      {"vehicles",
       {{{"name", "alpha"}, {"endpoint", "udp:127.0.0.1:" + std::to_string(alpha.port)}},
        {{"name", "bravo"},
         {"endpoint", "udpin:127.0.0.1:" + std::to_string(bravo_port)},
         {"sensor", "TURB"}}}},
      {"horizon", 4},
      {"replan_s", 0.5},
      {"on_link_loss", "keep"}};
  Answer linked = Call(server.port, "POST", mission + "/link", settings);
  ASSERT_EQ(linked.status, 201) << linked.body.dump();
  ASSERT_TRUE(alpha.Hears(5)) << "no heartbeat from the first server";

  // Killed and started again: the link is open again, as it was asked for.
  Kill(server, SIGKILL);
  server = StartServe(dir);
  ASSERT_GT(server.port, 0) << "server did not restart";
  EXPECT_TRUE(alpha.Hears(5)) << "the restarted server did not open the link again";
  Answer link = Call(server.port, "GET", mission + "/link");
  ASSERT_EQ(link.status, 200) << link.body.dump();
  EXPECT_EQ(link.body["settings"]["horizon"], 4);
  EXPECT_EQ(link.body["settings"]["on_link_loss"], "keep");
  EXPECT_EQ(link.body["settings"]["vehicles"][1]["sensor"], "TURB");
  EXPECT_EQ(link.body["vehicles"].size(), 2u);
  Answer state = Call(server.port, "GET", mission);
  EXPECT_EQ(state.body["link"], true);
  EXPECT_FALSE(state.body.contains("link_unopened")) << state.body.dump();
  // A mission whose boats are driven is not deleted under them.
  Answer refused = Call(server.port, "DELETE", mission);
  EXPECT_EQ(refused.status, 409);
  EXPECT_NE(refused.body.value("message", "").find("stop its link first"), std::string::npos)
      << refused.body.dump();

  // bravo's port taken while the server is down: the link is not opened, and says why.
  Kill(server, SIGKILL);
  {
    UdpSocket squatter(bravo_port);
    ASSERT_EQ(squatter.port, bravo_port);
    server = StartServe(dir);
    ASSERT_GT(server.port, 0) << "server did not start with a link it cannot open";
    state = Call(server.port, "GET", mission);
    EXPECT_EQ(state.body["link"], false);
    ASSERT_TRUE(state.body.contains("link_unopened")) << state.body.dump();
    EXPECT_NE(state.body["link_unopened"].value("reason", "").find("bravo"), std::string::npos)
        << state.body.dump();
    EXPECT_EQ(state.body["link_unopened"]["settings"], link.body["settings"]);
    link = Call(server.port, "GET", mission + "/link");
    EXPECT_EQ(link.status, 404);
    EXPECT_NE(link.body.value("message", "").find("not opened again"), std::string::npos)
        << link.body.dump();
    // Stopped for good: nothing to open at the next start.
    EXPECT_EQ(Call(server.port, "DELETE", mission + "/link").status, 204);
    state = Call(server.port, "GET", mission);
    EXPECT_FALSE(state.body.contains("link_unopened")) << state.body.dump();
  }
  Kill(server, SIGTERM);
  server = StartServe(dir);
  ASSERT_GT(server.port, 0) << "server did not restart";
  EXPECT_FALSE(alpha.Hears(1.5)) << "a stopped link was opened again";
  link = Call(server.port, "GET", mission + "/link");
  EXPECT_EQ(link.status, 404);
  EXPECT_NE(link.body.value("message", "").find("has no MAVLink link"), std::string::npos);
  // The mission can go now, and its link's folder (the .tlogs) with it.
  const std::string folder = dir + "/links/" + made.body["id"].get<std::string>();
  EXPECT_TRUE(std::filesystem::exists(folder + "/alpha.tlog"));
  EXPECT_EQ(Call(server.port, "DELETE", mission).status, 204);
  EXPECT_FALSE(std::filesystem::exists(folder));
}

}  // namespace
}  // namespace lakewatch
