// The server database's one schema, versioned by SQLite's PRAGMA user_version: migration
// k brings a database of version k to k + 1, each in its own transaction. Version 0 is a
// new file, or one written before the schema had a version (its tables are those of
// version 1, which are created only where missing).
#pragma once

#include "core/status.h"
#include "store/database.h"

namespace lakewatch {

inline constexpr int kSchemaVersion = 3;

// Brings `db` to kSchemaVersion. A database of a newer version (written by a newer
// server) is refused in words, never changed.
Status MigrateSchema(Database& db);

// The database's PRAGMA user_version.
Result<int> SchemaVersion(Database& db);

}  // namespace lakewatch
