#include "http/api_server.h"

#include <arpa/inet.h>
#include <malloc.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "mavlink/messages.h"
#include "render/image.h"
#include "server/server_fixture.h"
#include "store/database.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::ExpectError;
using testing::TestServer;
using testing::WsClient;

const json kMission = {
    {"map", "ypacarai"}, {"planner", "random"}, {"seed", 3}, {"sds", {0.007, 0.020, 0.056, 0.091}}};

TEST(ApiServer, HealthVersionAndOpenApiListEveryRoute) {
  TestServer s("basic");
  ASSERT_TRUE(s.server);
  EXPECT_EQ(s.Get("/healthz").body["status"], "ok");
  EXPECT_EQ(s.Get("/api/v1/version").body["api"], "v1");
  const json api = s.Get("/api/v1/openapi.json").body;
  EXPECT_EQ(api["openapi"], "3.0.3");
  for (const char* path :
       {"/api/v1/maps/{name}", "/api/v1/policies", "/api/v1/missions/{id}/step",
        "/api/v1/missions/{id}/frames/{step}/{layer}.{format}", "/api/v1/missions/{id}/plan",
        "/api/v1/missions/{id}/trajectories.geojson", "/api/v1/jobs/{id}/stop",
        "/api/v1/jobs/{id}/artifacts/{artifact}", "/api/v1/jobs/{id}/metrics"})
    EXPECT_TRUE(api["paths"].contains(path)) << path;
  EXPECT_TRUE(api["paths"]["/api/v1/missions"].contains("post"));
  EXPECT_TRUE(api["paths"]["/api/v1/jobs/{id}"].contains("delete"));
}

// Every route of the OpenAPI document, called for real with a valid request: each answers a
// success code the document lists for it, and none is left out.
TEST(ApiServer, EveryRouteAnswersASuccessCodeItsDocumentDeclares) {
  TestServer s("routes");
  const json api = s.Get("/api/v1/openapi.json").body;
  std::set<std::string> called;
  auto check = [&](const std::string& method, const std::string& route,
                   const TestServer::Reply& r) {
    std::string m = method;
    for (char& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    called.insert(m + " " + route);
    ASSERT_TRUE(api["paths"].contains(route) && api["paths"][route].contains(m))
        << m << " " << route;
    const json& responses = api["paths"][route][m]["responses"];
    EXPECT_TRUE(responses.contains(std::to_string(r.status)))
        << method << " " << route << " answered " << r.status << " " << r.raw.substr(0, 200)
        << "; documented: " << responses.dump();
  };
  check("GET", "/healthz", s.Get("/healthz"));
  check("GET", "/api/v1/version", s.Get("/api/v1/version"));
  check("GET", "/api/v1/openapi.json", s.Get("/api/v1/openapi.json"));
  check("GET", "/api/v1/maps", s.Get("/api/v1/maps"));
  check("GET", "/api/v1/maps/{name}", s.Get("/api/v1/maps/ypacarai"));
  check("GET", "/api/v1/policies", s.Get("/api/v1/policies"));
  check("POST", "/api/v1/maps/preview", s.Post("/api/v1/maps/preview", {{"map", "ypacarai"}}));
  check("POST", "/api/v1/session", s.Post("/api/v1/session", {{"token", "no token here"}}));
  check("DELETE", "/api/v1/session", s.Delete("/api/v1/session"));
  // A simulated mission, stepped, then run to its end and deleted.
  TestServer::Reply r = s.Post("/api/v1/missions", kMission);
  check("POST", "/api/v1/missions", r);
  const std::string m = "/api/v1/missions/" + r.body["id"].get<std::string>();
  check("GET", "/api/v1/missions", s.Get("/api/v1/missions"));
  check("GET", "/api/v1/missions/{id}", s.Get(m));
  check("PATCH", "/api/v1/missions/{id}", s.Patch(m, {{"name", "first"}}));
  check("POST", "/api/v1/missions/{id}/step", s.Post(m + "/step"));
  check("GET", "/api/v1/missions/{id}/steps", s.Get(m + "/steps"));
  check("GET", "/api/v1/missions/{id}/frames/{step}/{layer}.{format}",
        s.Get(m + "/frames/1/mean.png"));
  check("GET", "/api/v1/missions/{id}/trajectories.geojson", s.Get(m + "/trajectories.geojson"));
  check("GET", "/api/v1/missions/{id}/plan", s.Get(m + "/plan"));
  check("GET", "/api/v1/missions/{id}/plans.tar", s.Get(m + "/plans.tar"));
  check("GET", "/api/v1/missions/{id}/map.geojson", s.Get(m + "/map.geojson"));
  {
    const std::string slow =
        "/api/v1/missions/" + s.Post("/api/v1/missions", kMission).body["id"].get<std::string>();
    ASSERT_EQ(s.Post(slow + "/run", {{"step_delay_ms", 500}}).status, 202);
    check("POST", "/api/v1/missions/{id}/stop", s.Post(slow + "/stop"));
  }
  check("POST", "/api/v1/missions/{id}/run", s.Post(m + "/run"));
  s.WaitFor(m, [](const json& j) { return j.value("state", "") == "FINISHED"; });
  check("DELETE", "/api/v1/missions/{id}", s.Delete(m));
  // A field mission: readings, the next waypoints, its exports, a vehicle added, one retired.
  r = s.Post("/api/v1/missions",
             {{"mode", "field"},
              {"planner", "random"},
              {"budget", 20},
              {"vehicles",
               {{{"name", "alpha"}, {"sd", 0.01}, {"start", {{"cell", {46, 28}}}}},
                {{"name", "bravo"}, {"sd", 0.05}, {"start", {{"cell", {46, 31}}}}}}}});
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string f = "/api/v1/missions/" + r.body["id"].get<std::string>();
  check("POST", "/api/v1/missions/{id}/readings",
        s.Post(f + "/readings",
               {{"readings",
                 {{{"vehicle", "alpha"}, {"cell", {46, 28}}, {"value", 0.3}, {"time", 0}}}}}));
  check("GET", "/api/v1/missions/{id}/readings.csv", s.Get(f + "/readings.csv"));
  check("GET", "/api/v1/missions/{id}/next", s.Get(f + "/next"));
  check("POST", "/api/v1/missions/{id}/vehicles",
        s.Post(f + "/vehicles",
               {{"name", "charlie"}, {"sd", 0.02}, {"start", {{"cell", {42, 28}}}}}));
  check("POST", "/api/v1/missions/{id}/vehicles/{name}/retire",
        s.Post(f + "/vehicles/bravo/retire"));
  // Its MAVLink link to one boat, played here by a UDP socket that answers with a heartbeat.
  {
    const int boat = socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(boat, 0);
    sockaddr_in at{};
    at.sin_family = AF_INET;
    at.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(bind(boat, reinterpret_cast<sockaddr*>(&at), sizeof at), 0);
    socklen_t at_size = sizeof at;
    ASSERT_EQ(getsockname(boat, reinterpret_cast<sockaddr*>(&at), &at_size), 0);
    const timeval wait{5, 0};
    setsockopt(boat, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    const json settings = {
        {"vehicles",
         {{{"name", "alpha"},
           {"endpoint", "udp:127.0.0.1:" + std::to_string(ntohs(at.sin_port))}}}}};
    check("POST", "/api/v1/missions/{id}/link", s.Post(f + "/link", settings));
    uint8_t datagram[300];
    sockaddr_in server_at{};
    socklen_t server_size = sizeof server_at;
    ASSERT_GT(recvfrom(boat, datagram, sizeof datagram, 0, reinterpret_cast<sockaddr*>(&server_at),
                       &server_size),
              0);  // the server's first heartbeat
    mavlink::Sender rover(1, 1);
    mavlink::Heartbeat hb;
    hb.type = 10;  // MAV_TYPE_GROUND_ROVER
    hb.autopilot = 3;
    hb.custom_mode = mavlink::kRoverAuto;
    const std::vector<uint8_t> frame = rover.Encode(hb);
    ASSERT_EQ(sendto(boat, frame.data(), frame.size(), 0, reinterpret_cast<sockaddr*>(&server_at),
                     server_size),
              static_cast<ssize_t>(frame.size()));
    s.WaitFor(f + "/link",
              [](const json& j) { return j["vehicles"][0].value("state", "") == "connected"; });
    check("GET", "/api/v1/missions/{id}/link", s.Get(f + "/link"));
    check("POST", "/api/v1/missions/{id}/link/vehicles/{name}/{command}",
          s.Post(f + "/link/vehicles/alpha/hold"));
    // A reading from the boat where it is, then its .tlog replayed into the mission: the
    // reading the link posted live is there already.
    const json here = s.Get(f + "/next").body["vehicles"][0]["position"];
    mavlink::GlobalPositionInt position;
    position.lon = static_cast<int32_t>(here["lon"].get<double>() * 1e7);
    position.lat = static_cast<int32_t>(here["lat"].get<double>() * 1e7);
    mavlink::NamedValueFloat reading;
    reading.name = "CONC";
    reading.time_boot_ms = 5000;
    reading.value = 0.4f;
    for (const std::vector<uint8_t>& packet : {rover.Encode(position), rover.Encode(reading)})
      ASSERT_EQ(sendto(boat, packet.data(), packet.size(), 0,
                       reinterpret_cast<sockaddr*>(&server_at), server_size),
                static_cast<ssize_t>(packet.size()));
    s.WaitFor(f + "/link", [](const json& j) { return j.value("readings_posted", 0) == 1; });
    const TestServer::Reply tlog = s.Get(f + "/link/vehicles/alpha/tlog");
    check("GET", "/api/v1/missions/{id}/link/vehicles/{name}/tlog", tlog);
    const TestServer::Reply replayed = s.PostRaw(f + "/readings.tlog?vehicle=alpha", tlog.raw);
    check("POST", "/api/v1/missions/{id}/readings.tlog", replayed);
    EXPECT_EQ(replayed.body["readings_found"], 1) << replayed.raw;
    EXPECT_EQ(replayed.body["duplicates"], 1) << replayed.raw;
    check("DELETE", "/api/v1/missions/{id}/link", s.Delete(f + "/link"));
    close(boat);
  }
  // Jobs: a tiny evaluation to its end (artifacts), a larger one stopped.
  const json tiny = {
      {"type", "evaluate"},
      {"spec",
       {{"evaluation",
         {{"sds_sets", {{0.007, 0.020}}}, {"planners", {"random"}}, {"episodes", 2}}}}}};
  r = s.Post("/api/v1/jobs", tiny);
  check("POST", "/api/v1/jobs", r);
  const std::string j = "/api/v1/jobs/" + r.body["id"].get<std::string>();
  s.WaitFor(j, [](const json& b) { return b.value("state", "") == "SUCCEEDED"; });
  check("GET", "/api/v1/jobs", s.Get("/api/v1/jobs"));
  check("GET", "/api/v1/jobs/{id}", s.Get(j));
  check("PATCH", "/api/v1/jobs/{id}", s.Patch(j, {{"tags", {"smoke"}}}));
  check("GET", "/api/v1/jobs/{id}/logs", s.Get(j + "/logs"));
  check("GET", "/api/v1/jobs/{id}/metrics", s.Get(j + "/metrics"));
  const TestServer::Reply artifacts = s.Get(j + "/artifacts");
  check("GET", "/api/v1/jobs/{id}/artifacts", artifacts);
  ASSERT_FALSE(artifacts.body["items"].empty()) << artifacts.raw;
  check("GET", "/api/v1/jobs/{id}/artifacts/{artifact}",
        s.Get(artifacts.body["items"][0]["url"].get<std::string>()));
  check("DELETE", "/api/v1/jobs/{id}", s.Delete(j));
  json big = tiny;
  big["spec"]["evaluation"]["episodes"] = 500;
  r = s.Post("/api/v1/jobs", big);
  ASSERT_EQ(r.status, 201) << r.raw;
  check("POST", "/api/v1/jobs/{id}/stop",
        s.Post("/api/v1/jobs/" + r.body["id"].get<std::string>() + "/stop"));
  // Nothing in the document went uncalled.
  for (auto path = api["paths"].begin(); path != api["paths"].end(); ++path)
    for (auto op = path.value().begin(); op != path.value().end(); ++op)
      EXPECT_TRUE(called.count(op.key() + " " + path.key())) << op.key() << " " << path.key();
}

// A run can be stopped: the mission keeps its steps, is not done, and may run again.
TEST(ApiServer, ARunningMissionStopsAndMayRunAgain) {
  TestServer s("stop");
  const std::string m =
      "/api/v1/missions/" + s.Post("/api/v1/missions", kMission).body["id"].get<std::string>();
  ExpectError(s.Post(m + "/stop"), 409, "conflict");  // nothing runs yet
  ASSERT_EQ(s.Post(m + "/run", {{"step_delay_ms", 200}}).status, 202);
  s.WaitFor(m, [](const json& j) { return j.value("t", 0) >= 2; });
  const TestServer::Reply stopped = s.Post(m + "/stop");
  ASSERT_EQ(stopped.status, 202) << stopped.raw;
  EXPECT_EQ(stopped.body["state"], "STOPPING");
  const json after = s.WaitFor(
      m, [](const json& j) { return j.value("state", "") != "RUNNING"; }, 5);
  EXPECT_EQ(after["state"], "READY");
  EXPECT_FALSE(after["done"].get<bool>());
  const int t = after["t"];
  EXPECT_EQ(after["ended"], "stopped");
  EXPECT_EQ(after["reason"],
            "its run was stopped at step " + std::to_string(t) + " by a Stop request");
  EXPECT_LT(t, 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(s.Get(m).body["t"], t);  // no step after the stop
  ExpectError(s.Post(m + "/stop"), 409, "conflict");
  ASSERT_EQ(s.Post(m + "/run").status, 202);  // and on to the end
  const json done = s.WaitFor(m, [](const json& j) { return j.value("state", "") == "FINISHED"; });
  EXPECT_GT(done["t"].get<int>(), t);
  EXPECT_EQ(done["ended"], "budget");
  EXPECT_EQ(done["reason"], "every vehicle spent its budget of 100 cells");
}

// Why a mission ended is said: A Coruna's lawn mower from seed 3 runs into the shore until
// the fleet's 10 allowed collisions are spent, at step 10.
TEST(ApiServer, AMissionEndedOnItsCollisionLimitSaysSo) {
  TestServer s("collisions");
  const TestServer::Reply r =
      s.Post("/api/v1/missions", {{"map", "acoruna"}, {"planner", "lawnmower"}, {"seed", 3}});
  ASSERT_EQ(r.status, 201) << r.raw;
  EXPECT_FALSE(r.body.contains("ended"));
  const std::string m = "/api/v1/missions/" + r.body["id"].get<std::string>();
  ASSERT_EQ(s.Post(m + "/run", {{"step_delay_ms", 0}}).status, 202);
  const json done = s.WaitFor(m, [](const json& j) { return j.value("state", "") == "FINISHED"; });
  EXPECT_EQ(done["t"], 10);
  EXPECT_EQ(done["ended"], "collision_limit");
  EXPECT_EQ(done["reason"],
            "ended on its collision limit: 12 blocked moves, more than the 10 allowed");
}

// The runs table's API: labels written and searched, filters, every sortable column, a
// sorted walk that meets every row once, the count, archived rows out of the way.
TEST(ApiServer, MissionsListSortsFiltersSearchesAndLabels) {
  TestServer s("runs_table");
  std::vector<std::string> ids;
  const std::vector<std::pair<std::string, std::string>> made = {
      {"lawnmower", "ypacarai"}, {"random", "ypacarai"}, {"random", "acoruna"},
      {"lawnmower", "acoruna"},  {"random", "ypacarai"}, {"pso", "ypacarai"}};
  for (size_t k = 0; k < made.size(); ++k) {
    json body = {{"planner", made[k].first}, {"map", made[k].second}, {"seed", k}, {"budget", 8}};
    if (k == 1) body["name"] = "Morning survey";
    if (k == 1) body["tags"] = {"east-shore", "cal"};
    const TestServer::Reply r = s.Post("/api/v1/missions", body);
    ASSERT_EQ(r.status, 201) << r.raw;
    ids.push_back(r.body["id"]);
    ASSERT_EQ(s.Post("/api/v1/missions/" + ids.back() + "/run", {{"step_delay_ms", 0}}).status,
              202);
    s.WaitFor("/api/v1/missions/" + ids.back(),
              [](const json& j) { return j.value("state", "") == "FINISHED"; });
  }
  auto list = [&](const std::string& query) {
    const TestServer::Reply r = s.Get("/api/v1/missions?" + query);
    EXPECT_EQ(r.status, 200) << query << ": " << r.raw;
    return r.body;
  };
  auto idsOf = [](const json& page) {
    std::vector<std::string> out;
    for (const json& m : page["items"]) out.push_back(m["id"]);
    return out;
  };
  // The row carries what the table shows: labels, planner, map, final RMSE, step times.
  json first = list("order=newest&limit=1");
  EXPECT_EQ(first["total"], 6);
  const json& row = first["items"][0];
  EXPECT_EQ(row["id"], ids.back());
  EXPECT_EQ(row["planner"], "pso");
  EXPECT_EQ(row["map"], "ypacarai");
  const json state = s.Get("/api/v1/missions/" + ids.back()).body;
  EXPECT_DOUBLE_EQ(row["rmse"].get<double>(), state["metrics"]["rmse"].get<double>());
  EXPECT_DOUBLE_EQ(row["peak"].get<double>(), state["metrics"]["wrmse_peaks"].get<double>());
  EXPECT_GE(row["duration_s"].get<double>(), 0.0);
  EXPECT_EQ(row["name"], "");
  // Labels, given at creation and edited, are searched.
  EXPECT_EQ(idsOf(list("q=morning")), std::vector<std::string>{ids[1]});
  EXPECT_EQ(idsOf(list("tag=east-shore")), std::vector<std::string>{ids[1]});
  EXPECT_TRUE(idsOf(list("tag=east")).empty());  // a whole tag, not part of one
  TestServer::Reply edited =
      s.Patch("/api/v1/missions/" + ids[3], {{"notes", "the 100% case"}, {"tags", {"cal"}}});
  ASSERT_EQ(edited.status, 200) << edited.raw;
  EXPECT_EQ(edited.body["tags"], json({"cal"}));
  EXPECT_EQ(idsOf(list("q=100%25")), std::vector<std::string>{ids[3]});  // % is itself
  EXPECT_EQ(idsOf(list("tag=cal&order=newest")), (std::vector<std::string>{ids[3], ids[1]}));
  // Filters, and their count.
  const json random = list("planner=random&map=ypacarai");
  EXPECT_EQ(idsOf(random), (std::vector<std::string>{ids[1], ids[4]}));
  EXPECT_EQ(random["total"], 2);
  EXPECT_EQ(list("map=acoruna")["total"], 2);
  // Sorted by RMSE both ways; a walk of pages of 4 meets every mission once.
  std::vector<double> up;
  const json ascending = list("sort=rmse&limit=100");
  for (const json& m : ascending["items"]) up.push_back(m["rmse"]);
  ASSERT_EQ(up.size(), 6u);
  EXPECT_TRUE(std::is_sorted(up.begin(), up.end()));
  std::vector<double> down;
  std::set<std::string> seen;
  for (std::string token;;) {
    const json page =
        list("sort=rmse&dir=desc&limit=4" + (token.empty() ? "" : "&page_token=" + token));
    for (const json& m : page["items"]) {
      down.push_back(m["rmse"]);
      seen.insert(m["id"].get<std::string>());
    }
    if (!page.contains("next_page_token")) break;
    token = page["next_page_token"];
  }
  EXPECT_EQ(down, std::vector<double>(up.rbegin(), up.rend()));
  EXPECT_EQ(seen.size(), 6u);
  for (const char* column :
       {"created", "name", "planner", "map", "policy", "state", "steps", "peak", "duration"})
    EXPECT_EQ(list(std::string("sort=") + column)["items"].size(), 6u) << column;
  // Archived: out of the list, not gone.
  ASSERT_EQ(s.Patch("/api/v1/missions/" + ids[0], {{"archived", true}}).status, 200);
  EXPECT_EQ(list("")["total"], 5);
  EXPECT_EQ(idsOf(list("archived=only")), std::vector<std::string>{ids[0]});
  EXPECT_EQ(list("archived=all")["total"], 6);
  EXPECT_EQ(s.Get("/api/v1/missions/" + ids[0]).status, 200);
  // Mistakes are named.
  auto refused = [&](const std::string& query, const std::string& words) {
    const TestServer::Reply r = s.Get("/api/v1/missions?" + query);
    ExpectError(r, 400, "invalid_parameter");
    EXPECT_NE(r.body.value("message", "").find(words), std::string::npos) << r.raw;
  };
  refused("sort=colour", "sort: colour is not a column (known: ");
  refused("dir=up", "dir: expected \"asc\" or \"desc\"");
  refused("planer=random", "planer: not a parameter of this list (known: ");
  refused("archived=yes", "archived: expected");
  refused("created_after=yesterday", "created_after: expected a day (YYYY-MM-DD)");
  refused("sort=rmse&page_token=p12", "page_token: not a token of this sorted list");
  EXPECT_EQ(list("created_after=2000-01-01")["total"], 5);
  EXPECT_EQ(list("created_before=2000-01-01")["total"], 0);
  auto bad_label = [&](const json& body, const std::string& words) {
    const TestServer::Reply r = s.Patch("/api/v1/missions/" + ids[2], body);
    ExpectError(r, 400, "invalid_parameter");
    EXPECT_NE(r.body.value("message", "").find(words), std::string::npos) << r.raw;
  };
  bad_label({{"tags", {"has space"}}}, "tags: \"has space\" is not a tag");
  bad_label({{"name", std::string(81, 'x')}}, "name: expected text of at most 80 characters");
  bad_label({{"archived", "yes"}}, "archived: expected true or false");
  bad_label({{"colour", "red"}}, "colour: unknown key");
  ExpectError(s.Patch("/api/v1/missions/m-0000000000000000", {{"name", "x"}}), 404, "not_found");
}

// Jobs take the same labels and queries: a run's name is its policy's title.
TEST(ApiServer, JobsListSortsFiltersAndNamesTheirPolicies) {
  TestServer s("jobs_table");
  const json train = {{"type", "train"},
                      {"name", "tiny run"},
                      {"tags", {"smoke"}},
                      {"spec",
                       {{"episodes", 3},
                        {"learning_starts", 2},
                        {"batch_size", 16},
                        {"replay", {{"capacity", 5000}}},
                        {"eval", {{"every", 3}, {"episodes", 1}}}}}};
  TestServer::Reply r = s.Post("/api/v1/jobs", train);
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string trained = r.body["id"];
  EXPECT_EQ(r.body["name"], "tiny run");
  EXPECT_EQ(r.body["spec"].count("name"), 0u);  // a label, not part of the spec
  r = s.Post("/api/v1/jobs",
             {{"type", "evaluate"},
              {"spec", {{"evaluation", {{"planners", {"random"}}, {"episodes", 1}}}}}});
  ASSERT_EQ(r.status, 201) << r.raw;
  for (const std::string& id : {trained, r.body["id"].get<std::string>()})
    s.WaitFor("/api/v1/jobs/" + id,
              [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  EXPECT_EQ(s.Get("/api/v1/jobs?type=train").body["total"], 1);
  EXPECT_EQ(s.Get("/api/v1/jobs?q=tiny").body["items"][0]["id"], trained);
  EXPECT_EQ(s.Get("/api/v1/jobs?tag=smoke").body["total"], 1);
  EXPECT_EQ(s.Get("/api/v1/jobs?sort=name&dir=desc").body["items"][0]["id"], trained);
  EXPECT_EQ(s.Get("/api/v1/jobs?sort=duration").body["items"].size(), 2u);
  ExpectError(s.Get("/api/v1/jobs?type=bake"), 400, "invalid_parameter");
  // The policy it trained is titled by the run's name, renamed with it.
  auto title = [&]() {
    const json policies = s.Get("/api/v1/policies").body;
    for (const json& p : policies["items"])
      if (p["name"] == trained) return p.value("title", "");
    return std::string("(missing)");
  };
  EXPECT_EQ(title(), "tiny run");
  ASSERT_EQ(s.Patch("/api/v1/jobs/" + trained, {{"name", "renamed"}}).status, 200);
  EXPECT_EQ(title(), "renamed");
  ExpectError(s.Patch("/api/v1/jobs/j-0000000000000000", {{"name", "x"}}), 404, "not_found");
}

// Deleting a training job deletes its policy; the missions that planned with it keep their
// history (state, steps, frames, after a restart too) and say why they cannot step on.
TEST(ApiServer, MissionsKeepTheirHistoryWhenTheirPolicyIsDeleted) {
  TestServer s("policy_deleted");
  TestServer::Reply r = s.Post("/api/v1/jobs", {{"type", "train"},
                                                {"spec",
                                                 {{"episodes", 3},
                                                  {"learning_starts", 2},
                                                  {"batch_size", 16},
                                                  {"replay", {{"capacity", 5000}}},
                                                  {"eval", {{"every", 3}, {"episodes", 1}}}}}});
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string job = r.body["id"];
  s.WaitFor("/api/v1/jobs/" + job,
            [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  r = s.Post("/api/v1/missions", {{"planner", "ddqn"}, {"policy", job}, {"seed", 2}});
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string m = "/api/v1/missions/" + r.body["id"].get<std::string>();
  for (int k = 0; k < 3; ++k) ASSERT_EQ(s.Post(m + "/step").status, 200);
  const json before = s.Get(m + "/steps").body;
  ASSERT_EQ(s.Delete("/api/v1/jobs/" + job).status, 204);
  // A restart rebuilds the mission from its recorded actions, without the policy.
  s.server.reset();
  s.server = ApiServer::Start(s.options).take();
  s.client = std::make_unique<httplib::Client>("127.0.0.1", s.server->port());
  const TestServer::Reply state = s.Get(m);
  ASSERT_EQ(state.status, 200) << state.raw;
  EXPECT_EQ(state.body["t"], 3);
  EXPECT_EQ(state.body["ended"], "planner_gone");
  EXPECT_NE(state.body["reason"].get<std::string>().find("its history is kept, it cannot step on"),
            std::string::npos)
      << state.raw;
  EXPECT_EQ(s.Get(m + "/steps").body, before);
  EXPECT_EQ(s.Get(m + "/frames/3/mean.png").status, 200);
  EXPECT_EQ(s.Get(m + "/trajectories.geojson").status, 200);
  const TestServer::Reply step = s.Post(m + "/step");
  ExpectError(step, 409, "conflict");
  EXPECT_NE(step.body.value("message", "").find("cannot step on"), std::string::npos) << step.raw;
  ExpectError(s.Post(m + "/run"), 409, "conflict");
  EXPECT_EQ(s.Get("/api/v1/missions?policy=" + job).body["total"], 1);  // still listed
}

// The page's scripts are compressed with gzip even when brotli is offered (httplib's brotli
// runs at its slowest quality on every request: half a second for Leaflet).
TEST(ApiServer, StaticFilesAreGzippedNeverBrotli) {
  ServerOptions o;
  o.web_dir = std::string(LAKEWATCH_SOURCE_DIR) + "/web";
  TestServer s("static_gzip", o);
  s.client->set_decompress(false);
  const auto r = s.client->Get("/node_modules/leaflet/dist/leaflet-src.esm.js",
                               {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Encoding"), "gzip");
  const auto only_br = s.client->Get("/app.js", {{"Accept-Encoding", "br"}});
  ASSERT_TRUE(only_br);
  EXPECT_EQ(only_br->get_header_value("Content-Encoding"), "");
  EXPECT_NE(only_br->body.find("import"), std::string::npos);
}

// A training job always stops: its evaluations are bounded up front as an evaluation
// job's episodes are, and a stop asked during a long evaluation ends it within an episode.
TEST(ApiServer, ATrainingJobStopsEvenInsideALongEvaluation) {
  TestServer s("stop_in_eval");
  const TestServer::Reply refused =
      s.Post("/api/v1/jobs", {{"type", "train"},
                              {"spec",
                               {{"episodes", 100000},
                                {"learning_starts", 0},
                                {"eval", {{"every", 1}, {"episodes", 1000000}}}}}});
  ExpectError(refused, 400, "invalid_parameter");
  EXPECT_NE(
      refused.body.value("message", "").find("spec.eval: 100000 evaluations of 1000000 episodes"),
      std::string::npos)
      << refused.raw;
  const TestServer::Reply r =
      s.Post("/api/v1/jobs", {{"type", "train"},
                              {"spec",
                               {{"episodes", 2},
                                {"learning_starts", 0},
                                {"batch_size", 16},
                                {"replay", {{"capacity", 5000}}},
                                {"eval", {{"every", 1}, {"episodes", 10000}}}}}});
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string job = "/api/v1/jobs/" + r.body["id"].get<std::string>();
  s.WaitFor(job, [](const json& j) { return j.value("state", "") == "RUNNING"; });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // into its first evaluation
  const auto asked = std::chrono::steady_clock::now();
  ASSERT_EQ(s.Post(job + "/stop").status, 202);
  const json stopped = s.WaitFor(
      job, [](const json& j) { return j.value("state", "") == "STOPPED"; }, 10);
  EXPECT_EQ(stopped["state"], "STOPPED") << stopped.dump();
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  std::printf("stopped %.2f s after it was asked, inside an evaluation\n", took);
  EXPECT_LT(took, 5.0);
}

// A stored record this server cannot use is said as such (409 damaged_record), never a 500;
// a mission whose stored planner is unknown keeps its history; the list still lists both.
TEST(ApiServer, DamagedStoredMissionsAreConflictsNeverServerErrors) {
  TestServer s("damaged_records");
  const std::string a = s.Post("/api/v1/missions", kMission).body["id"];
  const std::string b = s.Post("/api/v1/missions", kMission).body["id"];
  ASSERT_EQ(s.Post("/api/v1/missions/" + b + "/step").status, 200);
  s.server.reset();
  {
    std::unique_ptr<Database> db = Database::Open(s.options.data_dir + "/lakewatch.db").take();
    ASSERT_TRUE(db->Execute("UPDATE missions SET spec = 'not json' WHERE id = ?1", {a}).ok());
    ASSERT_TRUE(db->Execute("UPDATE missions SET spec = json_set(spec, '$.planner', 'teleport')"
                            " WHERE id = ?1",
                            {b})
                    .ok());
  }
  s.server = ApiServer::Start(s.options).take();
  s.client = std::make_unique<httplib::Client>("127.0.0.1", s.server->port());
  const TestServer::Reply listed = s.Get("/api/v1/missions");
  ASSERT_EQ(listed.status, 200) << listed.raw;
  EXPECT_EQ(listed.body["total"], 2);
  for (const std::string& path : {"/api/v1/missions/" + a, "/api/v1/missions/" + a + "/steps"}) {
    const TestServer::Reply r = s.Get(path);
    ExpectError(r, 409, "damaged_record");
    EXPECT_NE(r.body.value("message", "").find("its spec is not JSON"), std::string::npos) << r.raw;
  }
  const TestServer::Reply kept = s.Get("/api/v1/missions/" + b);
  ASSERT_EQ(kept.status, 200) << kept.raw;
  EXPECT_EQ(kept.body["t"], 1);
  EXPECT_EQ(kept.body["ended"], "planner_gone");
  EXPECT_EQ(s.Get("/api/v1/missions/" + b + "/steps").body["items"].size(), 2u);
  ExpectError(s.Post("/api/v1/missions/" + b + "/step"), 409, "conflict");
}

// Resident memory of this process, in bytes.
double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

// Thirty-two 4096 x 4096 frames of different steps asked at once: each is drawn or refused
// with 503 (the budget holds 64 Mpx in flight); the server's memory peaks at most 1 GB above
// where it was, and once they are answered the drawing threads have given their large
// buffers back (within 100 MB). Before the budget: 3.4 GB at the peak, 2.1 GB kept.
TEST(ApiServer, LargeFramesAreDrawnWithinABudgetAndTheirMemoryGivenBack) {
  ServerOptions o;
  o.frame_cache_bytes = 0;  // every ask is drawn
  TestServer s("large_frames", o);
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run", {{"step_delay_ms", 0}}).status, 202);
  s.WaitFor("/api/v1/missions/" + id,
            [](const json& j) { return j.value("state", "") == "FINISHED"; });
  const double before = ResidentBytes();
  std::atomic<bool> asking{true};
  double peak = before;
  std::thread sampler([&] {
    while (asking) {
      peak = std::max(peak, ResidentBytes());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  constexpr int kAsks = 32;
  std::vector<int> status(kAsks, 0);
  std::vector<std::thread> askers;
  for (int k = 0; k < kAsks; ++k)
    askers.emplace_back([&, k] {
      httplib::Client c("127.0.0.1", s.server->port());
      c.set_read_timeout(120, 0);
      auto r = c.Get("/api/v1/missions/" + id + "/frames/" + std::to_string(k + 1) +
                     "/mean.png?size=4096x4096");
      status[k] = r ? r->status : -1;
      if (r && r->status == 503) {
        EXPECT_NE(r->body.find("renderer_busy"), std::string::npos) << r->body;
      }
    });
  for (std::thread& t : askers) t.join();
  asking = false;
  sampler.join();
  int drawn = 0;
  for (int k = 0; k < kAsks; ++k) {
    EXPECT_TRUE(status[k] == 200 || status[k] == 503) << k << ": " << status[k];
    drawn += status[k] == 200;
  }
  EXPECT_GE(drawn, 3);
  // Four 4096 x 4096 RGBA targets alone would be 256 MB kept. What the threads' malloc
  // arenas hold of the encodings the server's own trimmer gives back every 30 s: here, now.
  malloc_trim(0);
  const double kept = ResidentBytes() - before;
  std::printf("%d of %d drawn, peak %.1f MiB above the server before, %.1f MiB kept\n", drawn,
              kAsks, (peak - before) / (1 << 20), kept / (1 << 20));
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer holds freed memory in its quarantine (256 MiB by default) before reuse,
  // and its shadow of what the frames touched: measured 390 MiB kept under it.
  constexpr double kQuarantine = 384.0 * (1 << 20);
#else
  constexpr double kQuarantine = 0.0;
#endif
  EXPECT_LT(peak - before, 1024.0 * (1 << 20) + kQuarantine)
      << "peak " << (peak - before) / (1 << 20) << " MiB above the server before";
  EXPECT_LT(kept, 100.0 * (1 << 20) + kQuarantine)
      << "kept " << kept / (1 << 20) << " MiB after the frames";
}

// A stored job whose spec or result no longer reads is shown as a failed job with the
// reason damaged_record, in the list and alone, never a 500; the other jobs are as they were.
TEST(ApiServer, DamagedStoredJobsAreShownFailedNeverServerErrors) {
  TestServer s("damaged_jobs");
  const json tiny = {
      {"type", "evaluate"},
      {"spec",
       {{"evaluation",
         {{"sds_sets", {{0.007, 0.020}}}, {"planners", {"random"}}, {"episodes", 2}}}}}};
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) {
    const TestServer::Reply r = s.Post("/api/v1/jobs", tiny);
    ASSERT_EQ(r.status, 201) << r.raw;
    ids.push_back(r.body["id"]);
    s.WaitFor("/api/v1/jobs/" + ids.back(),
              [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  }
  s.server.reset();
  {
    std::unique_ptr<Database> db = Database::Open(s.options.data_dir + "/lakewatch.db").take();
    ASSERT_TRUE(db->Execute("UPDATE jobs SET spec = 'not json' WHERE id = ?1", {ids[0]}).ok());
    ASSERT_TRUE(db->Execute("UPDATE jobs SET result = '{' WHERE id = ?1", {ids[1]}).ok());
  }
  s.server = ApiServer::Start(s.options).take();
  s.client = std::make_unique<httplib::Client>("127.0.0.1", s.server->port());
  const TestServer::Reply listed = s.Get("/api/v1/jobs");
  ASSERT_EQ(listed.status, 200) << listed.raw;
  EXPECT_EQ(listed.body["total"], 3);
  for (int k = 0; k < 3; ++k) {
    const TestServer::Reply one = s.Get("/api/v1/jobs/" + ids[k]);
    ASSERT_EQ(one.status, 200) << one.raw;
    if (k < 2) {
      EXPECT_EQ(one.body["state"], "FAILED") << one.raw;
      EXPECT_EQ(one.body["reason"], "damaged_record") << one.raw;
    } else {
      EXPECT_EQ(one.body["state"], "SUCCEEDED") << one.raw;
    }
  }
  EXPECT_LT(s.Get("/api/v1/policies").status, 500);
}

TEST(ApiServer, MapsAndPolicies) {
  TestServer s("maps");
  const json maps = s.Get("/api/v1/maps").body;
  ASSERT_GE(maps["items"].size(), 2u);
  EXPECT_FALSE(maps["items"][0].contains("grid"));  // the list is light
  const json y = s.Get("/api/v1/maps/ypacarai").body;
  EXPECT_EQ(y["rows"], 58);
  EXPECT_EQ(y["grid"].size(), 58u);
  EXPECT_TRUE(y["georeference"].is_object());
  ExpectError(s.Get("/api/v1/maps/atlantis"), 404, "not_found");
  const json p = s.Get("/api/v1/policies").body;
  ASSERT_EQ(p["items"].size(), 2u) << p.dump();
  // The default is map-agnostic and fits every map; the Ypacarai specialist fits its own.
  const json& any = p["items"][0];
  EXPECT_EQ(any["name"], "ddqn-any-lake");
  EXPECT_EQ(any["default"], true);
  EXPECT_EQ(any["network"]["architecture"], "foveated-sigma");
  EXPECT_EQ(any["network"]["map_agnostic"], true);
  EXPECT_EQ(any["maps"], json({"acoruna", "ypacarai"}));
  // Its missions plan through the views of the grid it was trained through.
  EXPECT_EQ(any["network"]["views"], any["config"].value("grid_views", 1));
  const json& specialist = p["items"][1];
  EXPECT_EQ(specialist["name"], "ddqn-ypacarai");
  EXPECT_EQ(specialist["default"], false);
  EXPECT_EQ(specialist["config"]["network"]["architecture"], "egocentric");
  EXPECT_EQ(specialist["maps"], json({"ypacarai"}));
  EXPECT_NE(specialist["network"]["input"].get<std::string>().find("58x38"), std::string::npos);
}

TEST(ApiServer, TheDefaultDdqnPlansOnBothBuiltInMaps) {
  TestServer s("ddqn_maps");
  for (const char* map : {"ypacarai", "acoruna"}) {
    TestServer::Reply r = s.Post("/api/v1/missions", {{"planner", "ddqn"}, {"map", map}});
    ASSERT_EQ(r.status, 201) << map << ": " << r.raw;
    const std::string id = r.body["id"];
    r = s.Post("/api/v1/missions/" + id + "/step");
    ASSERT_EQ(r.status, 200) << map << ": " << r.raw;
    EXPECT_EQ(r.body["t"], 1) << map;
  }
}

TEST(ApiServer, MissionLifecycle) {
  TestServer s("missions");
  TestServer::Reply r = s.Post("/api/v1/missions", kMission);
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string id = r.body["id"];
  EXPECT_EQ(r.body["state"], "READY");
  EXPECT_EQ(r.body["agents"].size(), 4u);
  EXPECT_EQ(r.body["t"], 0);
  // One step, then its record.
  r = s.Post("/api/v1/missions/" + id + "/step");
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["t"], 1);
  EXPECT_EQ(s.Get("/api/v1/missions/" + id).body["t"], 1);
  // Run to the end in the background: 202, then FINISHED.
  r = s.Post("/api/v1/missions/" + id + "/run");
  EXPECT_EQ(r.status, 202) << r.raw;
  const json done = s.WaitFor("/api/v1/missions/" + id,
                              [](const json& j) { return j.value("state", "") == "FINISHED"; });
  const int last = done["t"];
  EXPECT_GE(last, 36);  // at least 36 steps in a 100-cell budget (docs/implementation-notes.md §3)
  const json steps = s.Get("/api/v1/missions/" + id + "/steps").body["items"];
  ASSERT_EQ(steps.size(), static_cast<size_t>(last + 1));
  for (int t = 0; t <= last; ++t) EXPECT_EQ(steps[t]["t"], t);
  EXPECT_EQ(s.Get("/api/v1/missions/" + id + "/steps?from=5&to=7").body["items"].size(), 3u);
  // A range that ends before it starts is a mistake, said as such (it answered 200 []).
  const TestServer::Reply backwards = s.Get("/api/v1/missions/" + id + "/steps?from=10&to=2");
  ExpectError(backwards, 400, "invalid_parameter");
  EXPECT_EQ(backwards.body.value("message", ""), "to: 2 is before from (10)");
  ExpectError(s.Post("/api/v1/missions/" + id + "/step"), 409, "conflict");
  ExpectError(s.Post("/api/v1/missions/" + id + "/run"), 409, "conflict");
  // A rendered layer is a PNG of the asked size; every layer draws.
  r = s.Get("/api/v1/missions/" + id + "/frames/10/uncertainty+trajectories.png?size=200x300");
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.content_type, "image/png");
  Result<Image> png = DecodePng(r.raw);
  ASSERT_TRUE(png.ok()) << png.message();
  EXPECT_EQ(png.value().width, 200);
  EXPECT_EQ(png.value().height, 300);
  for (const char* layer :
       {"truth", "mean", "uncertainty", "knowledge", "redundancy", "trajectories"})
    EXPECT_EQ(
        s.Get("/api/v1/missions/" + id + "/frames/" + std::to_string(last) + "/" + layer + ".png")
            .status,
        200)
        << layer;
  ExpectError(s.Get("/api/v1/missions/" + id + "/frames/999/mean.png"), 404, "not_found");
  // A recorded step's image never changes: an ETag the browser may keep for good, the same
  // bytes from the cache, 304 when the browser names its ETag.
  const std::string frame = "/api/v1/missions/" + id + "/frames/12/mean+trajectories.png";
  const TestServer::Reply rendered = s.Get(frame), again = s.Get(frame);
  ASSERT_EQ(rendered.status, 200);
  auto header = [](const TestServer::Reply& reply, const char* name) {
    auto it = reply.headers.find(name);
    return it == reply.headers.end() ? std::string() : it->second;
  };
  const std::string etag = header(rendered, "ETag");
  EXPECT_EQ(etag.size(), 18u) << etag;  // 16 hex digits in quotes
  EXPECT_EQ(header(rendered, "Cache-Control"), "public, max-age=31536000, immutable");
  EXPECT_EQ(again.raw, rendered.raw);
  EXPECT_EQ(header(again, "ETag"), etag);
  EXPECT_NE(header(s.Get("/api/v1/missions/" + id + "/frames/13/mean+trajectories.png"), "ETag"),
            etag);
  const httplib::Result not_modified =
      s.client->Get(frame.c_str(), httplib::Headers{{"If-None-Match", etag}});
  ASSERT_TRUE(not_modified);
  EXPECT_EQ(not_modified->status, 304);
  EXPECT_TRUE(not_modified->body.empty());
  // The same frame as an SVG (the drawing, at the size asked) and its cells as CSV: one row
  // per cell, the values those of the map.geojson's cells at that step. Each has its own ETag.
  const TestServer::Reply svg =
      s.Get("/api/v1/missions/" + id + "/frames/12/mean+trajectories.svg?size=200x300");
  ASSERT_EQ(svg.status, 200) << svg.raw;
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_EQ(
      svg.raw.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"200\" height=\"300\"", 0),
      0u);
  EXPECT_EQ(svg.raw.substr(svg.raw.size() - 7), "</svg>\n");
  EXPECT_NE(svg.raw.find("<polyline "), std::string::npos);  // the trajectories
  EXPECT_NE(header(svg, "ETag"), etag);
  const TestServer::Reply csv = s.Get("/api/v1/missions/" + id + "/frames/12/mean.csv");
  ASSERT_EQ(csv.status, 200) << csv.raw;
  EXPECT_EQ(csv.content_type, "text/csv");
  EXPECT_NE(header(csv, "Content-Disposition").find(id + "-mean-step12.csv"), std::string::npos);
  const json cells = s.Get("/api/v1/missions/" + id + "/map.geojson?step=12").body;
  std::istringstream lines(csv.raw);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "row,col,water,value");
  std::map<std::pair<int, int>, double> values;
  int rows = 0, water = 0;
  while (std::getline(lines, line)) {
    ++rows;
    int row = 0, col = 0, w = 0;
    double v = 0;
    if (std::sscanf(line.c_str(), "%d,%d,%d,%lf", &row, &col, &w, &v) == 4 && w == 1) {
      ++water;
      values[{row, col}] = v;
    }
  }
  EXPECT_EQ(rows, 58 * 38);
  ASSERT_EQ(water, static_cast<int>(cells["features"].size()));
  for (const json& f : cells["features"]) {
    const json& p = f["properties"];
    const std::pair<int, int> cell(p["row"].get<int>(), p["col"].get<int>());
    EXPECT_NEAR(values[cell], p["mean"].get<double>(), 1e-6);
  }
  ExpectError(s.Get("/api/v1/missions/" + id + "/frames/1/mean.gif"), 404, "not_found");
  ExpectError(s.Get("/api/v1/missions/" + id + "/frames/1/colour.png"), 400, "invalid_parameter");
  ExpectError(s.Get("/api/v1/missions/" + id + "/frames/1/mean.png?size=99999x2"), 400,
              "invalid_parameter");
  for (const char* size : {"64x64x64", "x64", "64x", "0064x00064", "64X64"})
    ExpectError(s.Get("/api/v1/missions/" + id + "/frames/1/mean.png?size=" + size), 400,
                "invalid_parameter");
  // Exports: GeoJSON lines in lon/lat near the lake, a QGroundControl plan per vehicle.
  r = s.Get("/api/v1/missions/" + id + "/trajectories.geojson");
  ASSERT_EQ(r.status, 200);
  const json g = json::parse(r.raw);
  ASSERT_EQ(g["features"].size(), 4u);
  const json first = g["features"][0]["geometry"]["coordinates"][0];
  EXPECT_NEAR(first[0].get<double>(), -57.3, 0.2);  // Ypacarai: lon -57.3, lat -25.3
  EXPECT_NEAR(first[1].get<double>(), -25.3, 0.2);
  r = s.Get("/api/v1/missions/" + id + "/plan?vehicle=2");
  ASSERT_EQ(r.status, 200);
  const json plan = json::parse(r.raw);
  EXPECT_EQ(plan["fileType"], "Plan");
  EXPECT_EQ(plan["mission"]["items"][0]["command"], 16);
  EXPECT_GT(plan["mission"]["items"].size(), 30u);
  ExpectError(s.Get("/api/v1/missions/" + id + "/plan?vehicle=9"), 400, "invalid_parameter");
  // Delete: gone afterwards.
  EXPECT_EQ(s.Delete("/api/v1/missions/" + id).status, 204);
  ExpectError(s.Get("/api/v1/missions/" + id), 404, "not_found");
}

TEST(ApiServer, SubmissionIdMakesCreationSafeToRetry) {
  TestServer s("retry");
  json body = kMission;
  body["submission_id"] = "client-42";
  const TestServer::Reply a = s.Post("/api/v1/missions", body);
  const TestServer::Reply b = s.Post("/api/v1/missions", body);
  EXPECT_EQ(a.status, 201);
  EXPECT_EQ(b.status, 200);
  EXPECT_EQ(a.body["id"], b.body["id"]);
  EXPECT_EQ(s.Get("/api/v1/missions").body["items"].size(), 1u);
}

TEST(ApiServer, PaginationWalksEveryItemOnce) {
  TestServer s("pages");
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(s.Post("/api/v1/missions", kMission).body["id"]);
  std::vector<std::string> seen;
  std::string token;
  int pages = 0;
  do {
    const json page =
        s.Get("/api/v1/missions?limit=2" + (token.empty() ? std::string() : "&page_token=" + token))
            .body;
    for (const json& m : page["items"]) seen.push_back(m["id"]);
    token = page.value("next_page_token", "");
    ++pages;
  } while (!token.empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(seen, ids);
  ExpectError(s.Get("/api/v1/missions?page_token=xyz"), 400, "invalid_parameter");
  ExpectError(s.Get("/api/v1/missions?limit=0"), 400, "invalid_parameter");
  ExpectError(s.Get("/api/v1/missions?limit=1000"), 400, "invalid_parameter");
  ExpectError(s.Get("/api/v1/jobs?limit=-3"), 400, "invalid_parameter");
  // Newest first, page by page, each item once (the runs tables' order).
  std::vector<std::string> newest;
  token.clear();
  pages = 0;
  do {
    const json page = s.Get("/api/v1/missions?order=newest&limit=2" +
                            (token.empty() ? std::string() : "&page_token=" + token))
                          .body;
    for (const json& m : page["items"]) newest.push_back(m["id"]);
    token = page.value("next_page_token", "");
    ++pages;
  } while (!token.empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(newest, std::vector<std::string>(ids.rbegin(), ids.rend()));
  const TestServer::Reply sideways = s.Get("/api/v1/missions?order=sideways");
  ExpectError(sideways, 400, "invalid_parameter");
  EXPECT_EQ(sideways.body.value("message", ""), "order: expected \"oldest\" or \"newest\"");
  ExpectError(s.Get("/api/v1/jobs?type=bake"), 400, "invalid_parameter");
}

TEST(ApiServer, BadMissionSpecsNameTheField) {
  TestServer s("badspec");
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"planner", "teleport"}}, "planner"},
      {{{"sds", json::array()}}, "sds"},
      {{{"sds", std::vector<double>(17, 0.1)}}, "sds"},  // over the 16-agent bound
      {{{"sds", {0.1, -1}}}, "sds"},
      {{{"seed", -1}}, "seed"},
      {{{"map", "../../etc/passwd"}}, "map"},
      {{{"map", "atlantis"}}, "map"},
      {{{"policy", "/etc/passwd"}}, "policy"},
      {{{"colour", "red"}}, "colour"},
      {{{"config", {{"fleet", {{"budget", -5}}}}}}, "budget"},
      {{{"planner", "ddqn"}, {"policy", "no-such"}}, "policy"},
      // a 58x38 network on a 62x46 map
      {{{"planner", "ddqn"}, {"policy", "ddqn-ypacarai"}, {"map", "acoruna"}}, "58x38"},
  };
  for (const auto& [body, field] : cases) {
    const TestServer::Reply r = s.Post("/api/v1/missions", body);
    ExpectError(r, 400, "invalid_parameter");
    EXPECT_NE(r.body.value("message", "").find(field), std::string::npos)
        << body.dump() << " -> " << r.raw;
  }
  EXPECT_EQ(s.Get("/api/v1/missions").body["items"].size(), 0u);
}

TEST(ApiServer, MalformedBodiesAre4xxAndTheServerGoesOn) {
  TestServer s("malformed");
  std::string deep(200000, '[');  // deep nesting must not blow the stack
  // Balanced, so that the parser accepts it: 120 000 levels inside a mission's config, a job
  // spec and a GeoJSON outline (each crashed the server before the depth limit).
  const std::string levels = std::string(120000, '[') + std::string(120000, ']');
  const std::string deep_config = "{\"config\":{\"a\":" + levels + "}}";
  const std::string deep_geojson =
      "{\"mode\":\"field\",\"map\":{\"geojson\":{\"type\":\"Polygon\",\"coordinates\":" + levels +
      "}}}";
  const std::string deep_spec = "{\"type\":\"train\",\"spec\":{\"$comment\":" + levels + "}}";
  const std::vector<std::string> bodies = {"{",         "}",
                                           "[]",        "null",
                                           "\"str\"",   "12",
                                           "{\"a\":}",  "{'a': 1}",
                                           "\xff\xfe",  "{\"seed\":1e400}",
                                           deep,        "{\"sds\":[0.1,]}",
                                           deep_config, deep_geojson,
                                           deep_spec};
  for (const std::string& body : bodies) {
    for (const char* path : {"/api/v1/missions", "/api/v1/jobs"}) {
      const TestServer::Reply r = s.PostRaw(path, body);
      EXPECT_GE(r.status, 400) << path << " " << body.substr(0, 20);
      EXPECT_LT(r.status, 500) << path << " body #" << (&body - &bodies[0]) << " "
                               << r.raw.substr(0, 300);
      EXPECT_TRUE(r.body.contains("error_code")) << r.raw;
    }
  }
  EXPECT_EQ(s.Get("/healthz").status, 200);
  EXPECT_EQ(s.Post("/api/v1/missions", kMission).status, 201);
}

TEST(ApiServer, UploadsOverTheCapAre413) {
  ServerOptions o;
  o.max_body_bytes = 64 * 1024;
  TestServer s("cap", o);
  json big = kMission;
  big["config"] = {{"$comment", std::string(100 * 1024, 'x')}};
  const TestServer::Reply r = s.Post("/api/v1/missions", big);
  ExpectError(r, 413, "payload_too_large");
  EXPECT_EQ(s.Get("/healthz").status, 200);
}

TEST(ApiServer, PathAndIdTricksNeverReachAFile) {
  ServerOptions o;
  o.web_dir = std::string(LAKEWATCH_SOURCE_DIR) + "/web";
  TestServer s("tricks", o);
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  const std::vector<std::string> tricks = {
      "../",
      "..%2f",
      "..\\",
      "..%5c",
      "%2e%2e%2f",
      "%2e%2e/%2e%2e",
      "%252e%252e%252f",
      "/etc/passwd",
      "%2fetc%2fpasswd",
      "m-0000%00",
      "%00",
      "m-..%2f..%2fjobs",
      "M-0123456789ABCDEF",
      id + "%2f..",
      id + "/../..",
  };
  for (const std::string& t : tricks) {
    for (const std::string& prefix : {std::string("/api/v1/missions/"),
                                      std::string("/api/v1/jobs/"), std::string("/api/v1/maps/"),
                                      std::string("/api/v1/jobs/j-0123456789abcdef/artifacts/")}) {
      const int code = s.Raw(prefix + t);
      EXPECT_TRUE(code == 400 || code == 404) << prefix + t << " -> " << code;
    }
    const int frame = s.Raw("/api/v1/missions/" + id + "/frames/0/" + t + ".png");
    EXPECT_TRUE(frame == 400 || frame == 404) << t << " -> " << frame;
  }
  // A NUL or control byte in a static path: refused, never cut to another file's name.
  EXPECT_EQ(s.Raw("/index.html"), 200);
  for (const char* path : {"/index.html%00.js", "/app.js%00", "/index.html%0a", "/%7f"}) {
    EXPECT_EQ(s.Raw(path), 400) << path;
  }
  // Static files: no way out of the web folder.
  for (const char* path : {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/..%2fREADME.md",
                           "/%2e%2e%2f%2e%2e%2fetc/passwd"}) {
    const int code = s.Raw(path);
    EXPECT_TRUE(code == 400 || code == 404) << path << " -> " << code;
  }
  EXPECT_EQ(s.Get("/api/v1/missions/" + id).status, 200);  // still serving
}

TEST(ApiServer, TokenHostAndOriginChecks) {
  ServerOptions o;
  o.token = "s3cret-token-0123456789";
  TestServer s("token", o);
  // Every API route needs the token, reads included; /healthz does not.
  EXPECT_EQ(s.Get("/api/v1/maps").status, 200);
  ExpectError(TestServer::Wrap(s.client->Get("/api/v1/maps")), 401, "unauthorized");
  EXPECT_EQ(TestServer::Wrap(s.client->Get("/healthz")).status, 200);
  TestServer::Reply r =
      TestServer::Wrap(s.client->Post("/api/v1/missions", kMission.dump(), "application/json"));
  ExpectError(r, 401, "unauthorized");
  r = TestServer::Wrap(s.client->Post("/api/v1/missions",
                                      {{"Authorization", "Bearer s3cret-token-0123456788"}},
                                      kMission.dump(), "application/json"));
  ExpectError(r, 401, "unauthorized");
  r = s.Post("/api/v1/missions", kMission);
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string id = r.body["id"];
  ExpectError(TestServer::Wrap(s.client->Delete(("/api/v1/missions/" + id).c_str())), 401,
              "unauthorized");
  // DNS rebinding: a Host that is not this server, on any method.
  ExpectError(TestServer::Wrap(s.client->Get("/api/v1/maps", {{"Host", "evil.example:80"}})), 403,
              "forbidden_host");
  ExpectError(TestServer::Wrap(s.client->Get("/api/v1/maps", {{"Origin", "http://evil.example"}})),
              403, "forbidden_origin");
  ExpectError(TestServer::Wrap(s.client->Post(
                  "/api/v1/missions",
                  {{"Authorization", "Bearer " + o.token}, {"Origin", "http://evil.example"}},
                  kMission.dump(), "application/json")),
              403, "forbidden_origin");
  // WebSocket upgrades need the token too.
  WsClient refused(s.server->ws_port(), "/missions/" + id);
  EXPECT_EQ(refused.WaitOpen(), -1);
  WsClient with_header(s.server->ws_port(), "/missions/" + id,
                       {{"Authorization", "Bearer " + o.token}});
  EXPECT_EQ(with_header.WaitOpen(), 1);
  WsClient with_protocol(s.server->ws_port(), "/missions/" + id,
                         {{"Sec-WebSocket-Protocol", "bearer." + o.token}});
  EXPECT_EQ(with_protocol.WaitOpen(), 1);
  // Constant-time comparison, by value.
  EXPECT_TRUE(ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abd"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abcd"));
}

// Every route of the OpenAPI document, its ids filled with made-up ones: with a token set,
// each answers 401 without it or with a wrong one (bar /healthz and signing in), and
// anything but 401 with it, as a header or as the cookie that signing in sets; with
// --public-read the GET routes answer without it and the rest still need it. A foreign
// Origin or Host is 403 on every one.
TEST(ApiServer, EveryRouteNeedsTheTokenUnlessPublicReadOpensTheReads) {
  for (const bool public_read : {false, true}) {
    ServerOptions o;
    o.token = "s3cret-token-0123456789";
    o.public_read = public_read;
    TestServer s(public_read ? "public_read" : "every_route", o);
    const json api = s.Get("/api/v1/openapi.json").body;
    ASSERT_TRUE(api.contains("paths")) << api.dump();
    // Signing in: a wrong token is refused, the right one sets an HttpOnly cookie.
    ExpectError(TestServer::Wrap(
                    s.client->Post("/api/v1/session", R"({"token": "nope"})", "application/json")),
                401, "unauthorized");
    const auto signed_in =
        s.client->Post("/api/v1/session", json{{"token", o.token}}.dump(), "application/json");
    ASSERT_TRUE(signed_in);
    ASSERT_EQ(signed_in->status, 204);
    const std::string cookie = signed_in->get_header_value("Set-Cookie");
    EXPECT_NE(cookie.find("HttpOnly"), std::string::npos) << cookie;
    EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos) << cookie;
    const std::string cookie_pair = cookie.substr(0, cookie.find(';'));
    int checked = 0;
    for (auto& [route, methods] : api["paths"].items()) {
      std::string path = route;
      for (size_t at; (at = path.find('{')) != std::string::npos;) {
        const size_t end = path.find('}', at);
        const std::string name = path.substr(at + 1, end - at - 1);
        path.replace(at, end - at + 1,
                     name == "step"    ? "0"
                     : name == "layer" ? "mean"
                                       : "x-0000000000000000");
      }
      for (auto& [method, op] : methods.items()) {
        const bool open =
            route == "/healthz" || route == "/api/v1/session" || (public_read && method == "get");
        auto call = [&](const httplib::Headers& headers) {
          const std::string body = "{}";
          if (method == "get") return TestServer::Wrap(s.client->Get(path.c_str(), headers));
          if (method == "delete") return TestServer::Wrap(s.client->Delete(path.c_str(), headers));
          return TestServer::Wrap(s.client->Post(path.c_str(), headers, body, "application/json"));
        };
        const int none = call({}).status;
        const int wrong = call({{"Authorization", "Bearer s3cret-token-0123456788"}}).status;
        const int header = call({{"Authorization", "Bearer " + o.token}}).status;
        const int with_cookie = call({{"Cookie", "theme=dark; " + cookie_pair}}).status;
        if (open) {
          EXPECT_NE(none, 401) << method << " " << path;
        } else {
          EXPECT_EQ(none, 401) << method << " " << path;
          EXPECT_EQ(wrong, 401) << method << " " << path;
        }
        EXPECT_NE(header, 401) << method << " " << path;
        EXPECT_NE(with_cookie, 401) << method << " " << path;
        // A foreign page or a foreign Host name is refused whatever the token, open
        // routes included.
        const std::string bearer = "Bearer " + o.token;
        EXPECT_EQ(call({{"Authorization", bearer}, {"Origin", "http://evil.example"}}).status, 403)
            << method << " " << path;
        EXPECT_EQ(call({{"Authorization", bearer}, {"Host", "evil.example:80"}}).status, 403)
            << method << " " << path;
        EXPECT_EQ(op.contains("security"), !open) << method << " " << route;
        ++checked;
      }
    }
    EXPECT_GT(checked, 30);
    // Streams follow the reads.
    const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
    WsClient ws(s.server->ws_port(), "/missions/" + id);
    EXPECT_EQ(ws.WaitOpen(), public_read ? 1 : -1);
  }
}

// The small cases of the hardening review, each as designed.
TEST(ApiServer, MethodsFramingSchemesHeadersAndStrictBodies) {
  ServerOptions o;
  o.token = "s3cret-token-0123456789";
  TestServer s("small_cases", o);
  // A method httplib does not know is a 405, not a 400 about Content-Length.
  EXPECT_EQ(s.Raw("/api/v1/maps", "FOO"), 405);
  // Content-Length and Transfer-Encoding together: refused (request smuggling).
  const std::string host = "Host: 127.0.0.1:" + std::to_string(s.server->port()) + "\r\n";
  EXPECT_EQ(s.RawRequest("POST /api/v1/missions HTTP/1.1\r\n" + host + "Authorization: Bearer " +
                         o.token +
                         "\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
                         "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
                         "2\r\n{}\r\n0\r\n\r\n"),
            400);
  // A chunked body is held to the same cap as it arrives: 2 MiB in 64 KiB chunks is a 413,
  // a small one is read.
  std::string chunked = "POST /api/v1/missions HTTP/1.1\r\n" + host + "Authorization: Bearer " +
                        o.token +
                        "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n"
                        "Connection: close\r\n\r\n";
  const std::string chunk(64 * 1024, ' ');
  char size_line[16];
  std::snprintf(size_line, sizeof size_line, "%zx\r\n", chunk.size());
  std::string big = chunked;
  for (int k = 0; k < 32; ++k) big += size_line + chunk + "\r\n";
  big += "0\r\n\r\n";
  EXPECT_EQ(s.RawRequest(big), 413);
  const std::string small_body = kMission.dump();
  std::snprintf(size_line, sizeof size_line, "%zx\r\n", small_body.size());
  EXPECT_EQ(s.RawRequest(chunked + size_line + small_body + "\r\n0\r\n\r\n"), 201);
  // The auth scheme is case-insensitive.
  EXPECT_EQ(
      TestServer::Wrap(s.client->Get("/api/v1/maps", {{"Authorization", "bearer " + o.token}}))
          .status,
      200);
  // Every answer says what it is and may not be framed.
  const auto health = s.client->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(health->get_header_value("X-Frame-Options"), "DENY");
  EXPECT_NE(health->get_header_value("Content-Security-Policy").find("frame-ancestors 'none'"),
            std::string::npos);
  // Bodies are strict: an unknown key of run, a planner no one knows in an evaluate job.
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  TestServer::Reply r = s.Post("/api/v1/missions/" + id + "/run", {{"bogus", 1}});
  ExpectError(r, 400, "invalid_parameter");
  EXPECT_NE(r.body["message"].get<std::string>().find("bogus: unknown key"), std::string::npos);
  r = s.Post("/api/v1/jobs",
             {{"type", "evaluate"},
              {"spec", {{"evaluation", {{"planners", {"lawnmower", "evil"}}, {"episodes", 1}}}}}});
  ExpectError(r, 400, "invalid_parameter");
  EXPECT_NE(r.body["message"].get<std::string>().find("\"evil\" is not one of"), std::string::npos)
      << r.raw;
  // Loopback is an address, not a prefix.
  EXPECT_TRUE(IsLoopback("127.0.0.1"));
  EXPECT_TRUE(IsLoopback("127.1.2.3"));
  EXPECT_TRUE(IsLoopback("localhost"));
  EXPECT_FALSE(IsLoopback("127.evil.example"));
  EXPECT_FALSE(IsLoopback("127.0.0.300"));
  EXPECT_FALSE(IsLoopback("127.0.0.1.evil.example"));
}

// A simulation keeps every step's maps: its budget may not ask for more steps than fit in
// kMissionStepMemoryBytes (Ypacarai: 2 204 cells, 256 MiB / (12 B x 2 204) = 10 149 steps of 2
// cells).
TEST(ApiServer, ARunawayBudgetIsRefusedInWordsAndAFittingOneIsTaken) {
  TestServer s("budget_cap");
  json spec = kMission;
  spec["budget"] = 1000000;
  const TestServer::Reply r = s.Post("/api/v1/missions", spec);
  ExpectError(r, 400, "invalid_parameter");
  EXPECT_NE(r.body["message"].get<std::string>().find(
                "budget: 1e+06 cells is over the 20298 that fit on map ypacarai"),
            std::string::npos)
      << r.raw;
  spec["budget"] = 20000;
  EXPECT_EQ(s.Post("/api/v1/missions", spec).status, 201);
}

TEST(ApiServer, ListensOnLocalhostByName) {
  ServerOptions o;
  o.host = "localhost";
  TestServer s("localhost", o);
  ASSERT_TRUE(s.server);
  // A browser on http://localhost:PORT/ sends that Host.
  const auto r =
      s.client->Get("/healthz", {{"Host", "localhost:" + std::to_string(s.server->port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(ApiServer, NonLoopbackWithoutTokenRefusesToStart) {
  ServerOptions o;
  o.host = "0.0.0.0";
  o.port = 0;
  o.ws_port = 0;
  o.data_dir = testing::FreshDir("open");
  Result<std::unique_ptr<ApiServer>> s = ApiServer::Start(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("without a token"), std::string::npos);
  EXPECT_TRUE(IsLoopback("127.0.0.1"));
  EXPECT_TRUE(IsLoopback("::1"));
  EXPECT_FALSE(IsLoopback("10.0.0.1"));
  std::filesystem::remove_all(o.data_dir);
}

// The Origin a browser sends must be the page's own: this server's scheme, the Host asked
// for and its port. X-Forwarded-Proto/Host name that page only under --trust-proxy (any
// client can send them); a stream's Origin is the HTTP page on the same host name.
TEST(ApiServer, OriginIsThePagesSchemeHostAndPortAndProxyHeadersOnlyWhenTrusted) {
  for (const bool trust : {false, true}) {
    ServerOptions o;
    o.trust_proxy = trust;
    TestServer s(trust ? "origin_trusted" : "origin", o);
    const std::string page = "http://127.0.0.1:" + std::to_string(s.server->port());
    auto get = [&](const httplib::Headers& headers) {
      return TestServer::Wrap(s.client->Get("/api/v1/maps", headers)).status;
    };
    EXPECT_EQ(get({{"Origin", page}}), 200);
    EXPECT_EQ(get({{"Origin", "HTTP://127.0.0.1:" + std::to_string(s.server->port())}}), 200);
    EXPECT_EQ(get({{"Origin", "https://127.0.0.1:" + std::to_string(s.server->port())}}), 403);
    EXPECT_EQ(get({{"Origin", "http://127.0.0.1:" + std::to_string(s.server->ws_port())}}), 403);
    EXPECT_EQ(get({{"Origin", "http://127.0.0.1"}}), 403);
    const httplib::Headers forwarded = {{"X-Forwarded-Proto", "https"},
                                        {"X-Forwarded-Host", "lake.example:8443"},
                                        {"Origin", "https://lake.example:8443"}};
    EXPECT_EQ(get(forwarded), trust ? 200 : 403);
    EXPECT_EQ(get({{"X-Forwarded-Proto", "https"},
                   {"X-Forwarded-Host", "lake.example:8443"},
                   {"Origin", "https://evil.example"}}),
              403);
    // The streams: from the HTTP page on the same host name, or the proxy's page.
    const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
    WsClient from_page(s.server->ws_port(), "/missions/" + id, {{"Origin", page}});
    EXPECT_EQ(from_page.WaitOpen(), 1);
    WsClient from_elsewhere(
        s.server->ws_port(), "/missions/" + id,
        {{"Origin", "http://evil.example:" + std::to_string(s.server->port())}});
    EXPECT_EQ(from_elsewhere.WaitOpen(), -1);
    WsClient through_proxy(s.server->ws_port(), "/missions/" + id,
                           {{"X-Forwarded-Proto", "https"},
                            {"X-Forwarded-Host", "lake.example:8443"},
                            {"Origin", "https://lake.example:8443"}});
    EXPECT_EQ(through_proxy.WaitOpen(), trust ? 1 : -1);
  }
}

// --tiles: the page's map view may load tiles from that origin (and only it): the CSP names
// it, /version gives the template; a template that is not one is refused in words.
TEST(ApiServer, ATileServerIsNamedInTheContentSecurityPolicy) {
  EXPECT_EQ(TileOrigin("https://{s}.tile.example.org/{z}/{x}/{y}.png").value(),
            "https://*.tile.example.org");
  EXPECT_EQ(TileOrigin("http://127.0.0.1:8090/tiles/{z}/{x}/{y}.png").value(),
            "http://127.0.0.1:8090");
  EXPECT_NE(TileOrigin("ftp://tiles/{z}/{x}/{y}").message().find("http:// or https://"),
            std::string::npos);
  EXPECT_NE(TileOrigin("https://tiles.example/{z}/{x}.png").message().find("no {y}"),
            std::string::npos);
  EXPECT_FALSE(TileOrigin("https://a.example;script-src *'/{z}/{x}/{y}").ok());
  ServerOptions o;
  o.tiles_url = "http://127.0.0.1:8090/tiles/{z}/{x}/{y}.png";
  TestServer s("tiles", o);
  const auto r = s.client->Get("/api/v1/version");
  ASSERT_TRUE(r);
  EXPECT_NE(r->get_header_value("Content-Security-Policy")
                .find("img-src 'self' data: blob: http://127.0.0.1:8090;"),
            std::string::npos)
      << r->get_header_value("Content-Security-Policy");
  EXPECT_EQ(json::parse(r->body)["tiles"], o.tiles_url);
}

TEST(ApiServer, BadTlsFilesAreRefusedInWordsBeforeListening) {
  ServerOptions o;
  o.port = 0;
  o.ws_port = 0;
  o.data_dir = testing::FreshDir("tls_bad");
  o.tls_cert = o.data_dir + "/missing-cert.pem";
  Result<std::unique_ptr<ApiServer>> s = ApiServer::Start(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("--tls-cert and --tls-key go together"), std::string::npos)
      << s.message();
  o.tls_key = o.data_dir + "/missing-key.pem";
  s = ApiServer::Start(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cannot use the TLS certificate " + o.tls_cert), std::string::npos)
      << s.message();
  std::filesystem::remove_all(o.data_dir);
}

TEST(ApiServer, MissionStreamDeliversEveryStepInOrder) {
  TestServer s("stream");
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  s.Post("/api/v1/missions/" + id + "/step");  // step 1 happens before anyone listens
  WsClient ws(s.server->ws_port(), "/missions/" + id);
  ASSERT_EQ(ws.WaitOpen(), 1);
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run").status, 202);
  const json done = s.WaitFor("/api/v1/missions/" + id,
                              [](const json& j) { return j.value("state", "") == "FINISHED"; });
  const int last = done["t"];
  // Every step, then word that the run ended (the page reads the state again).
  const std::vector<std::string> messages = ws.WaitMessages(static_cast<size_t>(last + 2));
  ASSERT_EQ(messages.size(), static_cast<size_t>(last + 2));
  for (int t = 0; t <= last; ++t) {
    const json m = json::parse(messages[t]);
    EXPECT_EQ(m["type"], "step");
    EXPECT_EQ(m["t"], t) << "message " << t;
    EXPECT_EQ(m["done"], t == last);
  }
  EXPECT_EQ(json::parse(messages.back()), json({{"type", "state"}, {"mission", id}}));
  // An unknown topic is refused at the upgrade.
  WsClient unknown(s.server->ws_port(), "/missions/m-0000000000000000");
  EXPECT_EQ(unknown.WaitOpen(), -1);
  WsClient nonsense(s.server->ws_port(), "/../etc/passwd");
  EXPECT_EQ(nonsense.WaitOpen(), -1);
}

// A subscriber that was cut off (a slow reader is closed with 1013) comes back with
// ?from=K and gets the steps from K on, then the live ones; a bad query closes the stream.
TEST(ApiServer, AStreamResumesFromAStep) {
  TestServer s("stream_from");
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  for (int k = 0; k < 5; ++k) ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
  WsClient ws(s.server->ws_port(), "/missions/" + id + "?from=3");
  ASSERT_EQ(ws.WaitOpen(), 1);
  std::vector<std::string> messages = ws.WaitMessages(3);
  ASSERT_EQ(messages.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(json::parse(messages[k])["t"], 3 + k);
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
  messages = ws.WaitMessages(4);
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(json::parse(messages[3])["t"], 6);
  // From the step after the last: nothing of the backlog, the next step whenever it comes.
  WsClient next(s.server->ws_port(), "/missions/" + id + "?from=7");
  ASSERT_EQ(next.WaitOpen(), 1);
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
  messages = next.WaitMessages(1);
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(json::parse(messages[0])["t"], 7);
  // Past that, or not a step: the stream is closed with the reason.
  for (const char* bad :
       {"?from=50", "?from=x", "?from=", "?to=3", "?from=-1", "?from=99999999999"}) {
    WsClient refused(s.server->ws_port(), "/missions/" + id + bad);
    refused.WaitOpen();
    EXPECT_TRUE(refused.WaitMessages(1, 2).empty()) << bad;
    EXPECT_EQ(refused.WaitOpen(), -2) << bad;  // closed with the reason
  }
}

// A mission running back to back (no delay, hundreds of steps) does not hold the reads of
// it up: its state, its steps and a frame each answer within about a step, not after the
// run (about 15 s here when reads waited on the lock).
TEST(ApiServer, ReadsStayFastWhileAMissionRuns) {
  TestServer s("reads_while_running");
  const json spec = {{"planner", "random"}, {"budget", 2000}};
  const std::string id = s.Post("/api/v1/missions", spec).body["id"];
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run", {{"step_delay_ms", 0}}).status, 202);
  // Frame 1 exists once the run has made its first step; before that its 404 is right.
  s.WaitFor("/api/v1/missions/" + id, [](const json& m) { return m.value("t", 0) >= 1; });
  using Clock = std::chrono::steady_clock;
  double slowest_ms = 0.0;
  for (int k = 0; k < 10; ++k)
    for (const std::string& path :
         {"/api/v1/missions/" + id, "/api/v1/missions/" + id + "/steps?to=3",
          "/api/v1/missions/" + id + "/frames/1/mean.png"}) {
      const Clock::time_point start = Clock::now();
      EXPECT_EQ(s.Get(path).status, 200) << path;
      slowest_ms = std::max(
          slowest_ms, std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
  const json state = s.Get("/api/v1/missions/" + id).body;
  EXPECT_EQ(state["state"], "RUNNING") << "the run ended before the reads: the test proves nothing";
  EXPECT_LT(slowest_ms, 1000.0);
  EXPECT_GT(state["t"].get<int>(), 0);
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/stop").status, 202);
  s.WaitFor("/api/v1/missions/" + id,
            [](const json& j) { return j.value("state", "") != "RUNNING"; });
}

// With no memory for idle missions, a finished mission is dropped once another is made, and
// its next read rebuilds it from the database to the same state and steps.
TEST(ApiServer, IdleMissionsBeyondTheBudgetAreDroppedAndRebuiltTheSame) {
  ServerOptions o;
  o.idle_mission_bytes = 0;
  TestServer s("idle_missions", o);
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run", {{"step_delay_ms", 0}}).status, 202);
  const json before = s.WaitFor("/api/v1/missions/" + id,
                                [](const json& m) { return m.value("state", "") == "FINISHED"; });
  const json steps_before = s.Get("/api/v1/missions/" + id + "/steps").body;
  // The run's thread lets go of the mission just after its last step.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(s.Post("/api/v1/missions", kMission).status, 201);  // drops the idle one
  ::testing::internal::CaptureStderr();
  const json after = s.Get("/api/v1/missions/" + id).body;
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("mission " + id + " rebuilt from the database"), std::string::npos) << log;
  EXPECT_EQ(after, before);
  EXPECT_EQ(s.Get("/api/v1/missions/" + id + "/steps").body, steps_before);
}

// A connection from `source` (a loopback address: 127.0.0.0/8 is all loopback on Linux) to
// the server on 127.0.0.1.
int ConnectFrom(const char* source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &from.sin_addr);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from), 0) << source;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to), 0) << std::strerror(errno);
  return fd;
}

// One GET from `source`: the whole answer, until the server closes (5 s at most).
std::string GetFrom(const char* source, int port, const std::string& path) {
  const int fd = ConnectFrom(source, port);
  const std::string request = "GET " + path +
                              " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nConnection: close\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string answer;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) answer.append(buf, n);
  ::close(fd);
  return answer;
}

// Slow clients that trickle their heads, 2 000 of them from one address: that address holds
// its share of the threads (64) and its connections beyond are answered 503 in words at
// once; /healthz from another address answers within 100 ms all along. Before the shares,
// the 512 threads were all held and /healthz waited for a head deadline (10 s).
TEST(ApiServer, AFloodFromOneAddressLeavesHealthzToTheOthers) {
  rlimit files{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &files), 0);
  files.rlim_cur = files.rlim_max;  // both ends of 2 000 connections are in this process
  ::setrlimit(RLIMIT_NOFILE, &files);
  if (files.rlim_cur < 4400)
    GTEST_SKIP() << "needs 4 400 open files, the limit is " << files.rlim_cur;
  TestServer s("slow_clients");
  const int port = s.server->port();
  std::vector<int> slow;
  std::mutex slow_mutex;
  auto open_slow = [&](size_t total) {
    while (slow.size() < total) {
      const int fd = ConnectFrom("127.0.0.1", port);
      const std::string start =
          "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n";
      ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
      std::lock_guard<std::mutex> lock(slow_mutex);
      slow.push_back(fd);
    }
  };
  std::atomic<bool> trickling{true};
  std::thread trickler([&] {
    while (trickling) {
      {
        std::lock_guard<std::mutex> lock(slow_mutex);
        for (int fd : slow) ::send(fd, "X-Slow: 1\r\n", 11, MSG_NOSIGNAL | MSG_DONTWAIT);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  for (const size_t n : {size_t{16}, size_t{200}, size_t{2000}}) {
    open_slow(n);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // each holds its thread
    std::vector<double> ms;
    for (int k = 0; k < 10; ++k) {
      const auto start = std::chrono::steady_clock::now();
      const std::string answer = GetFrom("127.0.0.2", port, "/healthz");
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      ASSERT_EQ(answer.substr(0, 12), "HTTP/1.1 200") << n << " slow clients: " << answer;
    }
    std::sort(ms.begin(), ms.end());
    std::printf(
        "%zu slow clients from 127.0.0.1: /healthz from 127.0.0.2 in %.2f ms (median), "
        "%.2f ms (slowest of 10)\n",
        n, ms[ms.size() / 2], ms.back());
    EXPECT_LT(ms.back(), 100.0) << n << " slow clients";
  }
  // The flooding address itself is told why, in words.
  const std::string refused = GetFrom("127.0.0.1", port, "/healthz");
  EXPECT_EQ(refused.substr(0, 12), "HTTP/1.1 503") << refused;
  EXPECT_NE(refused.find("too many connections from 127.0.0.1 (64 open, the most one address"),
            std::string::npos)
      << refused;
  trickling = false;
  trickler.join();
  for (int fd : slow) ::close(fd);
  // Its connections closed, the address is served again.
  for (int k = 0; k < 100; ++k) {
    if (GetFrom("127.0.0.1", port, "/healthz").substr(0, 12) == "HTTP/1.1 200") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_LT(k, 99) << "127.0.0.1 is still refused after its connections closed";
  }
}

TEST(ApiServer, EvaluationJobRunsAndItsArtifactsDownload) {
  TestServer s("evaljob");
  const json job = {{"type", "evaluate"},
                    {"spec",
                     {{"seed", 3},
                      {"evaluation",
                       {{"sds_sets", {{0.007, 0.020, 0.056, 0.091}}},
                        {"planners", {"ddqn", "random"}},
                        {"episodes", 3}}}}}};
  TestServer::Reply r = s.Post("/api/v1/jobs", job);
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string id = r.body["id"];
  EXPECT_EQ(r.body["progress"]["total"], 6);
  const json done = s.WaitFor("/api/v1/jobs/" + id,
                              [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  EXPECT_EQ(done["progress"]["done"], 6);
  const json listed = s.Get("/api/v1/jobs").body["items"];
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0]["id"], id);
  EXPECT_EQ(listed[0]["state"], "SUCCEEDED");
  ASSERT_EQ(done["result"]["groups"].size(), 2u);
  EXPECT_EQ(done["result"]["groups"][0]["planner"], "ddqn");
  EXPECT_GT(done["result"]["groups"][0]["metrics"]["rmse_100"]["mean"].get<double>(), 0.0);
  // ddqn paired with the walker on the same three episodes: the mean of the differences is
  // the difference of the means.
  const json& paired = done["result"]["paired"];
  ASSERT_EQ(paired.size(), 2u) << done["result"].dump();
  EXPECT_EQ(paired[0]["other"], "random");
  EXPECT_EQ(paired[0]["metric"], "rmse_100");
  EXPECT_EQ(paired[0]["episodes"], 3);
  EXPECT_NEAR(paired[0]["mean"].get<double>(),
              done["result"]["groups"][0]["metrics"]["rmse_100"]["mean"].get<double>() -
                  done["result"]["groups"][1]["metrics"]["rmse_100"]["mean"].get<double>(),
              1e-12);
  const json artifacts = s.Get("/api/v1/jobs/" + id + "/artifacts").body["items"];
  std::set<std::string> names;
  for (const json& a : artifacts) {
    names.insert(a["name"].get<std::string>());
    const TestServer::Reply f = s.Get(a["url"]);
    EXPECT_EQ(f.status, 200) << a.dump();
    EXPECT_EQ(f.raw.size(), a["bytes"].get<size_t>());
    if (a["content_type"] == "image/png") {
      EXPECT_TRUE(DecodePng(f.raw).ok()) << a["name"];
    }
  }
  // Each figure as PNG, SVG and the CSV of what it draws.
  std::set<std::string> expected = {"result.json", "table.md", "steps.csv"};
  for (const char* figure : {"rmse_1", "wrmse_peaks_1", "box_rmse_1", "box_return_1"})
    for (const char* format : {".png", ".svg", ".csv"})
      expected.insert(figure + std::string(format));
  EXPECT_EQ(names, expected);
  std::string box_csv;
  for (const json& a : artifacts)
    if (a["name"] == "box_rmse_1.csv") box_csv = s.Get(a["url"]).raw;
  EXPECT_EQ(box_csv.substr(0, box_csv.find('\n')), "group,RMSE at 100%");
  EXPECT_EQ(std::count(box_csv.begin(), box_csv.end(), '\n'),
            1 + 2 * done["result"]["groups"][0]["per_episode"]["rmse_100"].size());
  const json logs = s.Get("/api/v1/jobs/" + id + "/logs").body["items"];
  ASSERT_GE(logs.size(), 2u);
  EXPECT_EQ(logs.back()["body"]["line"], "finished");
  // A list of one type holds that type's jobs only, newest first.
  EXPECT_EQ(s.Get("/api/v1/jobs?order=newest&type=evaluate").body["items"][0]["id"], id);
  EXPECT_TRUE(s.Get("/api/v1/jobs?type=train").body["items"].empty());
  // Bad specs are named; the queue is bounded by episodes too.
  ExpectError(s.Post("/api/v1/jobs", {{"type", "bake"}}), 400, "invalid_parameter");
  ExpectError(s.Post("/api/v1/jobs",
                     {{"type", "evaluate"}, {"spec", {{"evaluation", {{"episodes", 100000}}}}}}),
              400, "invalid_parameter");
  ExpectError(s.Post("/api/v1/jobs", {{"type", "train"}, {"spec", {{"episodes", 10000000}}}}), 400,
              "invalid_parameter");
  ExpectError(s.Post("/api/v1/jobs", {{"type", "train"}, {"command", "rm -rf /"}}), 400,
              "invalid_parameter");
  // A job without a spec is refused: never the built-in 60 000-episode default.
  const TestServer::Reply no_spec = s.Post("/api/v1/jobs", {{"type", "train"}});
  ExpectError(no_spec, 400, "invalid_parameter");
  EXPECT_EQ(no_spec.body.value("message", ""),
            "spec: required (a training config, as configs/train/*.json)");
  // Stop and delete on a finished job: 409 and 204.
  ExpectError(s.Post("/api/v1/jobs/" + id + "/stop"), 409, "conflict");
  EXPECT_EQ(s.Delete("/api/v1/jobs/" + id).status, 204);
  ExpectError(s.Get("/api/v1/jobs/" + id), 404, "not_found");
}

// Several networks in one evaluation: each is its own planner, "ddqn:NAME", on the same
// episodes as the heuristics named; the page's evaluation form sends this.
TEST(ApiServer, EvaluationJobComparesSeveralPoliciesByName) {
  TestServer s("evalpolicies");
  const json job = {
      {"type", "evaluate"},
      {"spec",
       {{"seed", 3},
        {"policies", {"ddqn-any-lake", "ddqn-ypacarai"}},
        {"evaluation",
         {{"sds_sets", {{0.007, 0.020}}}, {"planners", {"lawnmower"}}, {"episodes", 2}}}}}};
  TestServer::Reply r = s.Post("/api/v1/jobs", job);
  ASSERT_EQ(r.status, 201) << r.raw;
  EXPECT_EQ(r.body["progress"]["total"], 6);  // 3 planners x 2 episodes
  const json done = s.WaitFor("/api/v1/jobs/" + r.body["id"].get<std::string>(),
                              [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  std::vector<std::string> planners;
  for (const json& g : done["result"]["groups"]) planners.push_back(g["planner"]);
  EXPECT_EQ(planners,
            (std::vector<std::string>{"ddqn:ddqn-any-lake", "ddqn:ddqn-ypacarai", "lawnmower"}));
  // Policies alone, with no heuristic: planners [] names none.
  json alone = job;
  alone["spec"]["evaluation"]["planners"] = json::array();
  r = s.Post("/api/v1/jobs", alone);
  ASSERT_EQ(r.status, 201) << r.raw;
  EXPECT_EQ(r.body["progress"]["total"], 4);
  EXPECT_EQ(s.Post("/api/v1/jobs/" + r.body["id"].get<std::string>() + "/stop").status, 202);
  // Each refusal names its field.
  auto refused = [&](json spec, const std::string& words) {
    const TestServer::Reply no = s.Post("/api/v1/jobs", {{"type", "evaluate"}, {"spec", spec}});
    ExpectError(no, 400, "invalid_parameter");
    EXPECT_NE(no.body.value("message", "").find(words), std::string::npos) << no.raw;
  };
  json spec = job["spec"];
  spec["policies"] = {"no-such-policy"};
  refused(spec, "spec.policies: policy: no policy named \"no-such-policy\"");
  spec["policies"] = {"ddqn-any-lake", "ddqn-any-lake"};
  refused(spec, "spec.policies: \"ddqn-any-lake\" is named twice");
  spec["policies"] = json::array();
  refused(spec, "spec.policies: expected 1 to 16 policy names");
  spec = job["spec"];
  spec["policy"] = "ddqn-any-lake";
  refused(spec, "spec.policies: give policy or policies, not both");
  spec = job["spec"];
  spec["evaluation"]["planners"] = {"ddqn"};
  refused(spec, "leave out \"ddqn\" when spec.policies names the networks");
  spec = job["spec"];
  spec.erase("policies");
  spec["evaluation"]["planners"] = json::array();
  refused(spec, "spec.evaluation.planners: empty");
}

TEST(ApiServer, EvaluationJobRunsAsShardsOnTheCoresAndMergesExactly) {
  TestServer s("shardjob");
  auto submit = [&](int shards) {
    const json job = {{"type", "evaluate"},
                      {"spec",
                       {{"seed", 5},
                        {"shards", shards},
                        {"planners", {{"random_walker", {{"carry_direction", true}}}}},
                        {"evaluation",
                         {{"sds_sets", {{0.007, 0.020, 0.056, 0.091}, {0.2, 0.3}}},
                          {"planners", {"random", "lawnmower"}},
                          {"episodes", 4}}}}}};
    const std::string id = s.Post("/api/v1/jobs", job).body["id"];
    return s.WaitFor("/api/v1/jobs/" + id,
                     [](const json& j) { return j.value("state", "") == "SUCCEEDED"; });
  };
  const json one = submit(1), three = submit(3);
  ASSERT_EQ(one["result"]["groups"].size(), 4u);
  for (size_t g = 0; g < 4; ++g) {
    EXPECT_EQ(one["result"]["groups"][g]["metrics"], three["result"]["groups"][g]["metrics"]) << g;
    EXPECT_EQ(one["result"]["groups"][g]["per_episode"],
              three["result"]["groups"][g]["per_episode"]);
  }
  ExpectError(s.Post("/api/v1/jobs", {{"type", "evaluate"}, {"spec", {{"shards", 0}}}}), 400,
              "invalid_parameter");
}

TEST(ApiServer, TrainJobStreamsProgressStopsAndDeletes) {
  ServerOptions o;
  o.max_queued_jobs = 1;
  TestServer s("trainjob", o);
  // Long enough to be stopped: episodes without updates are quick, but many.
  const json train = {{"type", "train"},
                      {"spec",
                       {{"episodes", 5000},
                        {"learning_starts", 1},
                        {"batch_size", 8},
                        {"replay", {{"capacity", 5000}}},
                        {"eval", {{"every", 2}, {"episodes", 1}}}}}};
  TestServer::Reply r = s.Post("/api/v1/jobs", train);
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string id = r.body["id"];
  WsClient ws(s.server->ws_port(), "/jobs/" + id);
  ASSERT_EQ(ws.WaitOpen(), 1);
  s.WaitFor("/api/v1/jobs/" + id, [](const json& j) {
    return j.value("state", "") == "RUNNING" && j["progress"]["done"].get<int>() >= 3;
  });
  // One more job waits (PENDING); a third is refused: the queue holds one.
  const TestServer::Reply second = s.Post("/api/v1/jobs", train);
  EXPECT_EQ(second.status, 201);
  const TestServer::Reply third = s.Post("/api/v1/jobs", train);
  ExpectError(third, 429, "queue_full");
  EXPECT_EQ(third.headers.count("Retry-After"), 1u);
  // Running: delete is refused, stop is accepted and ends it.
  ExpectError(s.Delete("/api/v1/jobs/" + id), 409, "conflict");
  EXPECT_EQ(s.Post("/api/v1/jobs/" + id + "/stop").status, 202);
  EXPECT_EQ(s.Post("/api/v1/jobs/" + second.body["id"].get<std::string>() + "/stop").status, 202);
  const json stopped = s.WaitFor("/api/v1/jobs/" + id,
                                 [](const json& j) { return j.value("state", "") == "STOPPED"; });
  EXPECT_LT(stopped["progress"]["done"].get<int>(), 5000);
  EXPECT_EQ(s.Get("/api/v1/jobs/" + second.body["id"].get<std::string>()).body["state"], "STOPPED");
  const json metrics = s.Get("/api/v1/jobs/" + id + "/metrics?limit=100").body["items"];
  ASSERT_GE(metrics.size(), 3u);
  EXPECT_EQ(metrics[0]["body"]["series"], "train");
  EXPECT_TRUE(metrics[0]["body"].contains("loss"));
  // The stream saw state, progress and metrics.
  bool progress = false, metric = false;
  for (const std::string& m : ws.WaitMessages(5)) {
    const json j = json::parse(m);
    progress |= j["type"] == "progress";
    metric |= j["type"] == "metric";
  }
  EXPECT_TRUE(progress);
  EXPECT_TRUE(metric);
  // Its policy and checkpoint are artifacts, and the policy is listed.
  const json artifacts = s.Get("/api/v1/jobs/" + id + "/artifacts").body["items"];
  std::vector<std::string> names;
  for (const json& a : artifacts) names.push_back(a["name"]);
  EXPECT_NE(std::find(names.begin(), names.end(), "policy.pt"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "checkpoint.pt"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "training_return.png"), names.end());
  bool listed = false;
  const json policies = s.Get("/api/v1/policies").body["items"];
  for (const json& p : policies) listed |= p["name"] == id;
  EXPECT_TRUE(listed) << policies.dump();
  EXPECT_EQ(s.Delete("/api/v1/jobs/" + id).status, 204);
  EXPECT_FALSE(std::filesystem::exists(s.options.data_dir + "/jobs/" + id));
}

}  // namespace
}  // namespace lakewatch
