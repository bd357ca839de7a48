// A mission on a full disk: the server's data folder on a small tmpfs in this test's own
// mount namespace (root only). A step is in the database before anyone sees it; a failed
// save ends the run as FAILED with the reason, the mission falls back to its last durable
// step, and once space returns it runs on from there to the same end as a mission that
// never met a full disk.
#include <sched.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <string>

#include "server/server_fixture.h"
#include "store/database.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::TestServer;

// Writes `path` until the file system is full.
void FillDisk(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  const std::string chunk(64 * 1024, 'x');
  while (std::fwrite(chunk.data(), 1, chunk.size(), f) == chunk.size() && std::fflush(f) == 0) {
  }
  std::fclose(f);
}

json WaitForState(TestServer& s, const std::string& id, const std::set<std::string>& states) {
  json state;
  for (int i = 0; i < 600; ++i) {
    state = s.Get("/api/v1/missions/" + id).body;
    if (states.count(state.value("state", ""))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return state;
}

// The step records the database holds for a mission, by t.
std::map<int, json> StoredSteps(const std::string& db_path, const std::string& id) {
  std::map<int, json> out;
  Result<std::unique_ptr<Database>> db = Database::Open(db_path);
  if (!db.ok()) return out;
  Result<std::vector<SqlRow>> rows =
      db.value()->Query("SELECT t, record FROM mission_steps WHERE mission_id = ?1", {id});
  if (!rows.ok()) return out;
  for (const SqlRow& r : rows.value()) out[static_cast<int>(r.Int(0))] = json::parse(r.Text(1));
  return out;
}

TEST(FullDisk, AStepIsDurableBeforeItIsVisibleAndAFullDiskLosesNone) {
  if (::geteuid() != 0) GTEST_SKIP() << "a private tmpfs needs root";
  ASSERT_EQ(::unshare(CLONE_NEWNS), 0) << std::strerror(errno);
  ASSERT_EQ(::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr), 0);
  const std::string disk = testing::FreshDir("full_disk");
  std::filesystem::create_directories(disk);
  ASSERT_EQ(::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=8m"), 0) << std::strerror(errno);
  const json spec = {{"planner", "lawnmower"}, {"seed", 5}};

  // The same mission on a disk with room: where it ends.
  TestServer reference("full_disk_reference");
  const std::string ref_id = reference.Post("/api/v1/missions", spec).body["id"];
  ASSERT_EQ(reference.Post("/api/v1/missions/" + ref_id + "/run").status, 202);
  const json ref_end = WaitForState(reference, ref_id, {"FINISHED"});
  ASSERT_EQ(ref_end["state"], "FINISHED");

  ServerOptions options;
  options.data_dir = disk + "/data";
  {
    TestServer s("full_disk", options);
    const std::string id = s.Post("/api/v1/missions", spec).body["id"];
    for (int k = 0; k < 3; ++k) ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
    FillDisk(disk + "/filler");
    ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run").status, 202);
    const json failed = WaitForState(s, id, {"FAILED", "FINISHED"});
    ASSERT_EQ(failed["state"], "FAILED") << failed.dump();
    EXPECT_NE(failed.value("reason", "").find("database"), std::string::npos) << failed.dump();
    // What the API says is what the database holds, step for step, with no hole (read once
    // the server is down: it holds its database's lock while it runs).
    const int t = failed["t"];
    EXPECT_GE(t, 3);
    const json steps = s.Get("/api/v1/missions/" + id + "/steps").body["items"];
    s.server.reset();
    const std::map<int, json> stored = StoredSteps(options.data_dir + "/lakewatch.db", id);
    ASSERT_EQ(stored.size(), static_cast<size_t>(t + 1));
    EXPECT_EQ(stored.rbegin()->first, t);
    ASSERT_EQ(steps.size(), static_cast<size_t>(t + 1));
    for (const json& step : steps) EXPECT_EQ(stored.at(step["t"].get<int>()), step);

    // Space returns: the mission (rebuilt from the database) runs on from its last durable
    // step to the reference's end.
    std::filesystem::remove(disk + "/filler");
    s.server = ApiServer::Start(s.options).take();
    s.client = std::make_unique<httplib::Client>("127.0.0.1", s.server->port());
    ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/run").status, 202);
    const json end = WaitForState(s, id, {"FINISHED", "FAILED"});
    ASSERT_EQ(end["state"], "FINISHED") << end.dump();
    EXPECT_EQ(end["t"], ref_end["t"]);
    EXPECT_EQ(end["metrics"], ref_end["metrics"]);
    s.server.reset();
    const std::map<int, json> all = StoredSteps(options.data_dir + "/lakewatch.db", id);
    EXPECT_EQ(all.size(), static_cast<size_t>(end["t"].get<int>() + 1));
    const json ref_steps = reference.Get("/api/v1/missions/" + ref_id + "/steps").body["items"];
    ASSERT_EQ(ref_steps.size(), all.size());
    for (const json& step : ref_steps) EXPECT_EQ(all.at(step["t"].get<int>()), step);
  }
  ::umount(disk.c_str());
  std::filesystem::remove_all(disk);
}

// The data folder made immutable while the server runs (chattr -R +i: every write, even
// SQLite's journal, fails): reads and writes answer 503 or 507 in words, never a 500, and
// the process lives (SQLite's memory-mapped -shm file once killed it with SIGBUS). Made
// writable again, the server goes on without a restart.
TEST(FullDisk, AnImmutableDataFolderGives503sAndTheServerLives) {
  if (::geteuid() != 0) GTEST_SKIP() << "chattr +i needs root";
  const json kMission = {{"planner", "lawnmower"}, {"seed", 1}};
  TestServer s("immutable");
  ASSERT_TRUE(s.server);
  const std::string id = s.Post("/api/v1/missions", kMission).body["id"];
  ASSERT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
  const std::string dir = s.options.data_dir;
  if (std::system(("chattr -R +i " + dir + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "the file system of " << dir << " has no immutable attribute";
  struct Writable {
    std::string dir;
    ~Writable() { (void)std::system(("chattr -R -i " + dir).c_str()); }
  } writable{dir};
  int answered = 0;
  for (int k = 0; k < 5; ++k) {
    const std::vector<TestServer::Reply> replies = {
        s.Get("/api/v1/missions"), s.Get("/api/v1/missions/" + id),
        s.Post("/api/v1/missions", kMission), s.Post("/api/v1/missions/" + id + "/step"),
        s.Get("/api/v1/jobs")};
    for (const TestServer::Reply& r : replies) {
      ASSERT_NE(r.status, 0) << "no answer: did the server die?";
      EXPECT_TRUE(r.status < 500 || r.status == 503 || r.status == 507) << r.status << " " << r.raw;
      if (r.status >= 500) {
        EXPECT_FALSE(r.body.value("message", "").empty()) << "a " << r.status << " without words";
      }
      ++answered;
    }
  }
  EXPECT_EQ(answered, 25);
  const TestServer::Reply refused = s.Post("/api/v1/missions", kMission);
  EXPECT_TRUE(refused.status == 503 || refused.status == 507) << refused.raw;
  std::printf("immutable data folder: a new mission answers %d: %s\n", refused.status,
              refused.body.value("message", "").c_str());
  // Writable again: the same server takes new missions and steps on.
  ASSERT_EQ(std::system(("chattr -R -i " + dir).c_str()), 0);
  TestServer::Reply made;
  for (int k = 0; k < 50; ++k) {
    made = s.Post("/api/v1/missions", kMission);
    if (made.status == 201) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(made.status, 201) << made.raw;
  EXPECT_EQ(s.Post("/api/v1/missions/" + id + "/step").status, 200);
  EXPECT_EQ(s.Get("/api/v1/missions/" + made.body["id"].get<std::string>()).status, 200);
}

}  // namespace
}  // namespace lakewatch
