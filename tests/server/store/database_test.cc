#include "store/database.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace lakewatch {
namespace {

TEST(Database, QueriesBindAndTransactionsRollBack) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("lakewatch_db_" + std::to_string(::getpid()) + ".db"))
                               .string();
  std::filesystem::remove(path);
  {
    std::unique_ptr<Database> db = Database::Open(path).take();
    ASSERT_TRUE(db->Execute("CREATE TABLE t(k INTEGER PRIMARY KEY, name TEXT, v REAL)").ok());
    // Parameters are bound, never spliced: a quote in a value is just a character.
    ASSERT_TRUE(db->Execute("INSERT INTO t(name, v) VALUES(?1, ?2)",
                            {std::string("a'); DROP TABLE t; --"), 1.5})
                    .ok());
    EXPECT_EQ(db->last_insert_rowid(), 1);
    std::vector<SqlRow> rows = db->Query("SELECT k, name, v FROM t").take();
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].Int(0), 1);
    EXPECT_EQ(rows[0].Text(1), "a'); DROP TABLE t; --");
    EXPECT_DOUBLE_EQ(rows[0].Real(2), 1.5);
    // A failing transaction leaves nothing behind.
    Status st = db->Transaction([](Database& d) {
      EXPECT_TRUE(d.Execute("INSERT INTO t(name, v) VALUES('b', 2)").ok());
      return Status::InvalidArgument("changed my mind");
    });
    EXPECT_EQ(st.message(), "changed my mind");
    EXPECT_EQ(db->Query("SELECT COUNT(*) FROM t").take()[0].Int(0), 1);
    EXPECT_TRUE(db->Query("SELECT * FROM t WHERE nonsense").message().find("nonsense") !=
                std::string::npos);
  }
  // Reopened: the data is on disk.
  std::unique_ptr<Database> again = Database::Open(path).take();
  EXPECT_EQ(again->Query("SELECT COUNT(*) FROM t").take()[0].Int(0), 1);
  EXPECT_FALSE(Database::Open("/nonexistent/dir/x.db").ok());
  std::filesystem::remove(path);
}

// A full disk and a failing one are told apart (HTTP 507 and 503 at the edge): SQLite's
// max_page_count stands in for the disk's end.
TEST(Database, AFullDiskIsInsufficientStorageNotAnInternalError) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("lakewatch_full_" + std::to_string(::getpid()) + ".db"))
                               .string();
  std::filesystem::remove(path);
  std::unique_ptr<Database> db = Database::Open(path).take();
  ASSERT_TRUE(db->Execute("CREATE TABLE t(v TEXT)").ok());
  ASSERT_TRUE(db->Query("PRAGMA max_page_count = 8").ok());
  Status full = Status::Ok();
  for (int k = 0; k < 1000 && full.ok(); ++k)
    full = db->Execute("INSERT INTO t(v) VALUES(?1)", {std::string(4000, 'x')}).status();
  ASSERT_FALSE(full.ok());
  EXPECT_EQ(full.code(), StatusCode::kIo);
  EXPECT_EQ(full.reason(), "insufficient_storage") << full.message();
  // The server is its database's only user: no memory-mapped -shm file to fault on.
  EXPECT_FALSE(std::filesystem::exists(path + "-shm"));
  db.reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
}

}  // namespace
}  // namespace lakewatch
