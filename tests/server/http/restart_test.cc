// kill -9 during a training job, restart on the same data folder: the job list is
// intact, the running job is FAILED with reason server_restart, and a finished mission
// answers exactly as before. Runs the real binary as a child process.
#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::Child;
using testing::StartServe;

json GetJson(int port, const std::string& path) {
  httplib::Client client("127.0.0.1", port);
  auto r = client.Get(path.c_str());
  return r ? json::parse(r->body, nullptr, false) : json();
}

TEST(Restart, KillNineDuringTrainingLosesNothingFinished) {
  const std::string dir = testing::FreshDir("restart");
  Child first = StartServe(dir);
  ASSERT_GT(first.port, 0) << "server did not start";
  httplib::Client client("127.0.0.1", first.port);
  // A finished mission, and a long training job.
  auto m =
      client.Post("/api/v1/missions", R"({"planner": "lawnmower", "seed": 5})", "application/json");
  ASSERT_TRUE(m && m->status == 201);
  const std::string mission = json::parse(m->body)["id"];
  client.Post(("/api/v1/missions/" + mission + "/run").c_str(), "{}", "application/json");
  json before;
  for (int i = 0; i < 200; ++i) {
    before = GetJson(first.port, "/api/v1/missions/" + mission);
    if (before.value("state", "") == "FINISHED") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(before["state"], "FINISHED");
  auto j = client.Post("/api/v1/jobs",
                       R"({"type": "train", "spec": {"episodes": 100000, "learning_starts": 100000,
                           "replay": {"capacity": 10000}}})",
                       "application/json");
  ASSERT_TRUE(j && j->status == 201);
  const std::string job = json::parse(j->body)["id"];
  for (int i = 0; i < 400; ++i) {
    const json s = GetJson(first.port, "/api/v1/jobs/" + job);
    if (s.value("state", "") == "RUNNING" && s["progress"]["done"].get<int>() > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(::kill(first.pid, SIGKILL), 0);
  ::waitpid(first.pid, nullptr, 0);

  Child second = StartServe(dir);
  ASSERT_GT(second.port, 0) << "server did not restart";
  const json jobs = GetJson(second.port, "/api/v1/jobs");
  ASSERT_EQ(jobs["items"].size(), 1u);
  EXPECT_EQ(jobs["items"][0]["id"], job);
  EXPECT_EQ(jobs["items"][0]["state"], "FAILED");
  EXPECT_EQ(jobs["items"][0]["reason"], "server_restart");
  const json after = GetJson(second.port, "/api/v1/missions/" + mission);
  EXPECT_TRUE(after.contains("state")) << after.dump();
  EXPECT_EQ(after["state"], "FINISHED");
  EXPECT_EQ(after["t"], before["t"]);
  EXPECT_EQ(after["metrics"], before["metrics"]);  // replayed to the same episode exactly
  EXPECT_EQ(after["agents"], before["agents"]);
  ::kill(second.pid, SIGTERM);
  int status = 0;
  ::waitpid(second.pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);  // a clean stop on SIGTERM
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".out");
}

}  // namespace
}  // namespace lakewatch
