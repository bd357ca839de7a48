#include "store/schema.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;
using testing::TestServer;

TEST(Schema, ANewDatabaseGetsTheCurrentVersionAndMigratingTwiceChangesNothing) {
  const std::string dir = testing::FreshDir("schema_new");
  std::filesystem::create_directories(dir);
  std::unique_ptr<Database> db = Database::Open(dir + "/x.db").take();
  EXPECT_EQ(SchemaVersion(*db).value(), 0);
  ASSERT_TRUE(MigrateSchema(*db).ok());
  EXPECT_EQ(SchemaVersion(*db).value(), kSchemaVersion);
  for (const char* table : {"missions", "mission_steps", "field_events", "field_readings", "jobs",
                            "job_events", "artifacts"})
    EXPECT_EQ(db->Query(std::string("SELECT COUNT(*) FROM ") + table).value()[0].Int(0), 0)
        << table;
  ASSERT_TRUE(MigrateSchema(*db).ok());
  EXPECT_EQ(SchemaVersion(*db).value(), kSchemaVersion);
  db.reset();
  std::filesystem::remove_all(dir);
}

TEST(Schema, ADatabaseOfANewerServerIsRefusedInWordsAndLeftAlone) {
  const std::string dir = testing::FreshDir("schema_newer");
  std::filesystem::create_directories(dir);
  {
    std::unique_ptr<Database> db = Database::Open(dir + "/lakewatch.db").take();
    ASSERT_TRUE(db->Execute("PRAGMA user_version = 99").ok());
  }
  ServerOptions options;
  options.port = options.ws_port = 0;
  options.data_dir = dir;
  Result<std::unique_ptr<ApiServer>> s = ApiServer::Start(options);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("schema version 99 was written by a newer Lakewatch"),
            std::string::npos)
      << s.message();
  std::unique_ptr<Database> db = Database::Open(dir + "/lakewatch.db").take();
  EXPECT_EQ(SchemaVersion(*db).value(), 99);
  EXPECT_TRUE(db->Query("SELECT name FROM sqlite_master WHERE type = 'table'").value().empty());
  db.reset();
  std::filesystem::remove_all(dir);
}

// A damaged database is refused at start in words, never served with a 5xx on every request;
// --new-database keeps it aside, whole, and begins a new one.
TEST(Schema, ADamagedDatabaseIsRefusedAtStartOrKeptAsideWithNewDatabase) {
  const std::string dir = testing::FreshDir("schema_damaged");
  ServerOptions options;
  options.port = options.ws_port = 0;
  options.data_dir = dir;
  {
    std::unique_ptr<ApiServer> s = ApiServer::Start(options).take();  // a whole database
  }
  {
    std::unique_ptr<Database> db = Database::Open(dir + "/lakewatch.db").take();
    ASSERT_TRUE(db->Execute("DROP TABLE mission_steps").ok());
  }
  Result<std::unique_ptr<ApiServer>> refused = ApiServer::Start(options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("has no table mission_steps: restore it from a backup, or "
                                   "start with --new-database"),
            std::string::npos)
      << refused.message();
  // Not a database at all.
  std::filesystem::remove(dir + "/lakewatch.db-wal");
  std::ofstream(dir + "/lakewatch.db", std::ios::trunc) << std::string(8192, 'x');
  refused = ApiServer::Start(options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("is damaged"), std::string::npos) << refused.message();
  options.new_database = true;
  Result<std::unique_ptr<ApiServer>> fresh = ApiServer::Start(options);
  ASSERT_TRUE(fresh.ok()) << fresh.message();
  fresh.value().reset();
  int aside = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind("lakewatch.db.damaged-", 0) == 0) {
      ++aside;
      EXPECT_EQ(std::filesystem::file_size(e.path()), 8192u);  // kept whole
    }
  EXPECT_EQ(aside, 1);
  std::filesystem::remove_all(dir);
}

// testdata/lakewatch-unversioned.db was written by the server before its schema had a
// version: a finished simulation mission (submission_id "old-sim", 7 steps), a field
// mission with two readings ("old-field") and a finished evaluate job ("old-eval").
TEST(Schema, ADatabaseWrittenBeforeVersionsOpensInTodaysServer) {
  const std::string dir = testing::FreshDir("schema_old");
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(
      std::string(LAKEWATCH_SOURCE_DIR) + "/tests/server/store/testdata/lakewatch-unversioned.db",
      dir + "/lakewatch.db");
  ServerOptions options;
  options.data_dir = dir;
  {
    TestServer s("schema_old", options);
    ASSERT_TRUE(s.server);
    const json missions = s.Get("/api/v1/missions").body;
    ASSERT_EQ(missions["items"].size(), 2u) << missions.dump();
    std::string simulation, field;
    for (const json& m : missions["items"])
      (m["spec"]["mode"] == "field" ? field : simulation) = m["id"].get<std::string>();
    const json sim = s.Get("/api/v1/missions/" + simulation).body;
    EXPECT_EQ(sim["state"], "FINISHED");
    EXPECT_EQ(sim["t"], 7);
    EXPECT_EQ(sim["spec"]["submission_id"], "old-sim");
    EXPECT_EQ(s.Get("/api/v1/missions/" + simulation + "/steps").body["items"].size(), 8u);
    // Schema 3's columns, filled in from the spec and the last step of each old mission.
    for (const json& m : missions["items"]) {
      EXPECT_EQ(m["planner"], m["spec"]["planner"]) << m.dump();
      EXPECT_EQ(m["name"], "");
      EXPECT_EQ(m["archived"], false);
    }
    const json steps = s.Get("/api/v1/missions/" + simulation + "/steps").body["items"];
    const json listed = s.Get("/api/v1/missions?mode=simulation").body;
    ASSERT_EQ(listed["total"], 1);
    EXPECT_DOUBLE_EQ(listed["items"][0]["rmse"].get<double>(),
                     steps.back()["metrics"]["rmse"].get<double>());
    EXPECT_TRUE(s.Get("/api/v1/missions?mode=field").body["items"][0]["rmse"].is_null());
    const json f = s.Get("/api/v1/missions/" + field).body;
    EXPECT_EQ(f["readings"], 2);
    EXPECT_EQ(s.Get("/api/v1/missions/" + field + "/frames/0/mean.png").status, 200);
    const json jobs = s.Get("/api/v1/jobs").body;
    ASSERT_EQ(jobs["items"].size(), 1u);
    EXPECT_EQ(jobs["items"][0]["state"], "SUCCEEDED");
    EXPECT_EQ(jobs["items"][0]["submission_id"], "old-eval");
    EXPECT_EQ(jobs["items"][0]["executor"], "local");  // schema 2's column, for an old job
    EXPECT_FALSE(jobs["items"][0].contains("cluster"));
    // The old records take new ones beside them.
    EXPECT_EQ(s.Post("/api/v1/missions", {{"planner", "lawnmower"}, {"budget", 5}}).status, 201);
    s.server.reset();
    std::unique_ptr<Database> db = Database::Open(dir + "/lakewatch.db").take();
    EXPECT_EQ(SchemaVersion(*db).value(), kSchemaVersion);
  }
}

}  // namespace
}  // namespace lakewatch
