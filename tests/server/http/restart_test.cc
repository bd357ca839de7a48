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

// A mission run to its end on the server at `port`: its final state.
json FinishedMission(int port) {
  httplib::Client client("127.0.0.1", port);
  auto m =
      client.Post("/api/v1/missions", R"({"planner": "lawnmower", "seed": 5})", "application/json");
  if (!m || m->status != 201) return json();
  const std::string mission = json::parse(m->body)["id"];
  client.Post(("/api/v1/missions/" + mission + "/run").c_str(), "{}", "application/json");
  json state;
  for (int i = 0; i < 200; ++i) {
    state = GetJson(port, "/api/v1/missions/" + mission);
    if (state.value("state", "") == "FINISHED") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return state;
}

TEST(Restart, KillNineDuringTrainingLosesNothingFinished) {
  const std::string dir = testing::FreshDir("restart");
  Child first = StartServe(dir);
  ASSERT_GT(first.port, 0) << "server did not start";
  httplib::Client client("127.0.0.1", first.port);
  // A finished mission, and a long training job.
  const json before = FinishedMission(first.port);
  ASSERT_EQ(before.value("state", ""), "FINISHED") << before.dump();
  const std::string mission = before["id"];
  auto j = client.Post("/api/v1/jobs",
                       R"({"type": "train", "spec": {"episodes": 100000, "learning_starts": 99999,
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

// Four first reads at once of a mission that a restarted server has not rebuilt yet: one
// replay answers them all, each the same as before the restart.
TEST(Restart, ConcurrentFirstReadsRebuildAMissionOnce) {
  const std::string dir = testing::FreshDir("single_flight");
  Child first = StartServe(dir);
  ASSERT_GT(first.port, 0) << "server did not start";
  const json before = FinishedMission(first.port);
  ASSERT_EQ(before.value("state", ""), "FINISHED") << before.dump();
  const std::string mission = before["id"];
  ASSERT_EQ(::kill(first.pid, SIGKILL), 0);
  ::waitpid(first.pid, nullptr, 0);

  const std::string log = dir + ".err";
  Child second = StartServe(dir, 0, log);
  ASSERT_GT(second.port, 0) << "server did not restart";
  std::vector<json> seen(4);
  std::vector<std::thread> readers;
  for (json& s : seen)
    readers.emplace_back([&] { s = GetJson(second.port, "/api/v1/missions/" + mission); });
  for (std::thread& t : readers) t.join();
  for (const json& s : seen) {
    EXPECT_EQ(s.value("t", -1), before["t"]) << s.dump();
    EXPECT_EQ(s["metrics"], before["metrics"]);
  }
  ::kill(second.pid, SIGTERM);
  ::waitpid(second.pid, nullptr, 0);
  std::ifstream in(log);
  int rebuilt = 0;
  for (std::string line; std::getline(in, line);)
    rebuilt += line.find("mission " + mission + " rebuilt") != std::string::npos;
  EXPECT_EQ(rebuilt, 1);
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".out");
  std::filesystem::remove(log);
}

// SIGTERM while a training job is deep in a long evaluation: the server stops the job and
// ends within 10 s, cleanly (exit 0); the job is not left RUNNING for the next server.
TEST(Restart, SigtermEndsTheServerWithinTenSecondsEvenDuringAnEvaluation) {
  const std::string dir = testing::FreshDir("sigterm");
  Child server = StartServe(dir);
  ASSERT_GT(server.port, 0) << "server did not start";
  httplib::Client client("127.0.0.1", server.port);
  auto j = client.Post("/api/v1/jobs",
                       R"({"type": "train", "spec": {"episodes": 2, "learning_starts": 0,
                           "batch_size": 16, "replay": {"capacity": 5000},
                           "eval": {"every": 1, "episodes": 10000}}})",
                       "application/json");
  ASSERT_TRUE(j && j->status == 201) << (j ? j->body : "no answer");
  const std::string job = json::parse(j->body)["id"];
  for (int i = 0; i < 400; ++i) {
    if (GetJson(server.port, "/api/v1/jobs/" + job).value("state", "") == "RUNNING") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // into its first evaluation
  const auto asked = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(server.pid, SIGTERM), 0);
  int status = 0;
  pid_t ended = 0;
  while ((ended = ::waitpid(server.pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - asked < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  if (ended == 0) {
    ::kill(server.pid, SIGKILL);
    ::waitpid(server.pid, &status, 0);
  }
  std::printf("SIGTERM during an evaluation: the server ended in %.2f s\n", took);
  EXPECT_EQ(ended, server.pid) << "still running 30 s after SIGTERM";
  EXPECT_LT(took, 10.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  Child next = StartServe(dir);
  ASSERT_GT(next.port, 0) << "server did not restart";
  const std::string state = GetJson(next.port, "/api/v1/jobs/" + job).value("state", "");
  EXPECT_NE(state, "RUNNING");
  EXPECT_NE(state, "");
  ::kill(next.pid, SIGTERM);
  ::waitpid(next.pid, nullptr, 0);
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".out");
}

}  // namespace
}  // namespace lakewatch
