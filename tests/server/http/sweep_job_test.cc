// A training sweep through the real HTTP API: every point trained, its curves tagged with
// the point, its policies downloadable and listed, and the points compared with a heuristic
// in one table; bad sweeps refused at submission with the key named.
#include <set>

#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::ExpectError;
using testing::TestServer;

json TinySweep() {
  return {{"base",
           {{"episodes", 4},
            {"learning_starts", 1},
            {"batch_size", 8},
            {"replay", {{"capacity", 2000}}},
            {"eval", {{"every", 2}, {"episodes", 1}}}}},
          {"grid", {{"environment.seed", {0, 1}}}},
          {"evaluate",
           {{"seed", 5},
            {"evaluation",
             {{"sds_sets", {{0.007, 0.020, 0.056, 0.091}}},
              {"planners", {"lawnmower"}},
              {"episodes", 2}}}}}};
}

TEST(SweepJob, TrainsEveryPointAndComparesThemInOneTable) {
  TestServer s("sweepjob");
  TestServer::Reply r = s.Post("/api/v1/jobs", {{"type", "sweep"}, {"spec", TinySweep()}});
  ASSERT_EQ(r.status, 201) << r.raw;
  const std::string id = r.body["id"];
  EXPECT_EQ(r.body["progress"]["total"], 2 * 4 + 3 * 2);  // episodes trained + evaluated
  const json done = s.WaitFor("/api/v1/jobs/" + id, [](const json& j) {
    return j.value("state", "") == "SUCCEEDED" || j.value("state", "") == "FAILED";
  });
  ASSERT_EQ(done["state"], "SUCCEEDED") << done.dump();
  EXPECT_EQ(done["progress"]["done"], 14);
  // Each point with its values, its episodes and its last greedy evaluation.
  const json points = done["result"]["points"];
  ASSERT_EQ(points.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(points[k]["point"], k);
    EXPECT_EQ(points[k]["values"], (json{{"environment.seed", k}}));
    EXPECT_EQ(points[k]["state"], "done");
    EXPECT_EQ(points[k]["episodes"], 4);
    EXPECT_EQ(points[k]["last_eval"]["episode"], 4);
    EXPECT_GT(points[k]["last_eval"]["wrmse_peaks_100"].get<double>(), 0.0);
  }
  // One table: the heuristic, then each point's policy.
  const json groups = done["result"]["evaluation"]["groups"];
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0]["planner"], "lawnmower");
  EXPECT_EQ(groups[1]["planner"], "ddqn:point-0");
  EXPECT_EQ(groups[2]["planner"], "ddqn:point-1");
  for (const json& g : groups) {
    EXPECT_GT(g["metrics"]["rmse_100"]["mean"].get<double>(), 0.0);
    EXPECT_EQ(g["per_episode"]["rmse_100"].size(), 2u);
  }
  // Training metrics name their point: both points' curves, two evaluations each.
  std::set<std::pair<int, std::string>> series;
  std::string token;
  do {
    const json page = s.Get("/api/v1/jobs/" + id + "/metrics?limit=5" +
                            (token.empty() ? "" : "&page_token=" + token))
                          .body;
    for (const json& m : page["items"])
      series.insert({m["body"]["point"].get<int>(), m["body"]["series"].get<std::string>()});
    token = page.value("next_page_token", "");
  } while (!token.empty());
  EXPECT_EQ(series, (std::set<std::pair<int, std::string>>{
                        {0, "train"}, {0, "eval"}, {1, "train"}, {1, "eval"}}));
  // Every point's files are artifacts; the policies download whole.
  std::set<std::string> names;
  const json artifacts = s.Get("/api/v1/jobs/" + id + "/artifacts").body["items"];
  for (const json& a : artifacts) {
    names.insert(a["name"].get<std::string>());
    if (a["name"] == "point-1/policy.pt") {
      const TestServer::Reply f = s.Get(a["url"]);
      EXPECT_EQ(f.status, 200);
      EXPECT_EQ(f.raw.size(), a["bytes"].get<size_t>());
    }
  }
  for (const char* want : {"sweep.json", "point-0/policy.pt", "point-0/eval.csv", "point-1/log.csv",
                           "point-1/policy.pt", "result.json", "table.md", "rmse_1.png"})
    EXPECT_EQ(names.count(want), 1u) << want;
  // Each point is a named policy a mission can plan with.
  std::set<std::string> listed;
  const json policies = s.Get("/api/v1/policies").body["items"];
  for (const json& p : policies)
    if (p["source"] == "sweep") listed.insert(p["name"].get<std::string>());
  EXPECT_EQ(listed, (std::set<std::string>{id + "/point-0", id + "/point-1"}));
  const TestServer::Reply mission =
      s.Post("/api/v1/missions", {{"planner", "ddqn"},
                                  {"policy", id + "/point-1"},
                                  {"config", {{"seed", 2}, {"fleet", {{"budget", 6}}}}}});
  EXPECT_EQ(mission.status, 201) << mission.raw;
  ExpectError(s.Post("/api/v1/missions", {{"planner", "ddqn"}, {"policy", id + "/point-7"}}), 400,
              "invalid_parameter");
}

TEST(SweepJob, BadSweepsAreRefusedAtSubmissionWithTheKeyNamed) {
  TestServer s("sweepbad");
  auto refused = [&](const json& spec, const std::string& words) {
    const TestServer::Reply r = s.Post("/api/v1/jobs", {{"type", "sweep"}, {"spec", spec}});
    ExpectError(r, 400, "invalid_parameter");
    EXPECT_NE(r.body.value("message", "").find(words), std::string::npos) << r.raw;
  };
  json spec = TinySweep();
  spec["evaluate"]["evaluation"]["planners"] = {"ddqn"};
  refused(spec, "spec.evaluate.evaluation.planners");
  spec = TinySweep();
  spec["evaluate"]["map"] = "acoruna";  // an egocentric network plans on its own map only
  refused(spec, "spec.evaluate.map: point 0 trains a egocentric network on \"ypacarai\"");
  spec = TinySweep();
  spec["base"]["colour"] = "blue";
  refused(spec, "colour");
  spec = TinySweep();
  spec["grid"]["learner.learning_rate"] = json::array();
  refused(spec, "sweep.grid.learner.learning_rate: expected a non-empty list");
  spec = TinySweep();
  spec["grid"]["environment.seed"] = json::array();
  for (int k = 0; k < 65; ++k) spec["grid"]["environment.seed"].push_back(k);
  refused(spec, "65 points is over the limit of 64");
  spec = TinySweep();
  spec["base"]["episodes"] = 10000000;
  refused(spec, "episodes: at most");
  spec = TinySweep();
  spec["evaluate"]["policy"] = "ddqn-any-lake";
  refused(spec, "spec.evaluate: the sweep's own points");
  spec = TinySweep();
  spec["runs"] = 3;
  refused(spec, "runs");
  EXPECT_TRUE(s.Get("/api/v1/jobs").body["items"].empty());
}

}  // namespace
}  // namespace lakewatch
