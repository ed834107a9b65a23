// The migration mechanism: an older store is upgraded step by step in one
// transaction; a failing step leaves it as it was.

#include "db/internal/migrations.h"

#include <gtest/gtest.h>

#include "db/internal/connection.h"
#include "db/store.h"
#include "store_fixture.h"

namespace affmap::db::internal {
namespace {

using testing::RawDb;
using testing::TempDir;

std::vector<Migration> steps_to(int version) {
  std::vector<Migration> steps = {
      {1, "base", "CREATE TABLE a (id INTEGER PRIMARY KEY);"},
      {2, "add b", "CREATE TABLE b (id INTEGER PRIMARY KEY); INSERT INTO a VALUES (7);"},
      {3, "column", "ALTER TABLE a ADD COLUMN note TEXT NOT NULL DEFAULT 'x';"}};
  steps.resize(static_cast<std::size_t>(version));
  return steps;
}

TEST(Migrations, AnOlderStoreIsUpgradedInOrder) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  {
    Connection c(path, Connection::Mode::read_write_create);
    EXPECT_EQ(check_schema(c, steps_to(1)), 0);
    migrate(c, steps_to(1));
    EXPECT_EQ(check_schema(c, steps_to(1)), 1);
  }
  {
    Connection c(path, Connection::Mode::read_write_create);
    EXPECT_EQ(check_schema(c, steps_to(3)), 1);
    migrate(c, steps_to(3));
  }
  RawDb raw(path);
  EXPECT_EQ(raw.integer("PRAGMA user_version"), 3);
  EXPECT_EQ(raw.text("SELECT note FROM a WHERE id = 7"), "x");
}

TEST(Migrations, AFailingStepLeavesTheFileAtItsVersion) {
  TempDir dir;
  const std::string path = dir.file("m.db");
  {
    Connection c(path, Connection::Mode::read_write_create);
    migrate(c, steps_to(1));
  }
  auto steps = steps_to(3);
  steps[2].sql = "ALTER TABLE no_such_table ADD COLUMN x;";
  {
    Connection c(path, Connection::Mode::read_write_create);
    try {
      migrate(c, steps);
      FAIL();
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find("upgrading the store schema to version 3 (column) failed"),
                std::string::npos)
          << e.what();
    }
  }
  RawDb raw(path);
  EXPECT_EQ(raw.integer("PRAGMA user_version"), 1);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM sqlite_master WHERE name = 'b'"), 0);
}

TEST(Migrations, TheCompiledSchemaIsDbSchemaSql) {
  std::ifstream in(std::string(AFFMAP_SOURCE_DIR) + "/db/schema.sql");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(std::string(schema_sql()), text);
  EXPECT_EQ(migrations().back().version, 1);
}

}  // namespace
}  // namespace affmap::db::internal
