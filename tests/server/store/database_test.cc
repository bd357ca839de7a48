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

}  // namespace
}  // namespace lakewatch
