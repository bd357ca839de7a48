#include "store/schema.h"

#include <string>
#include <vector>

namespace lakewatch {

namespace {

// migrations[k] takes version k to k + 1.
const std::vector<std::vector<const char*>>& Migrations() {
  static const std::vector<std::vector<const char*>> all = {
      // 0 -> 1: missions, their steps and field logs; jobs, their events and artifacts.
      {"CREATE TABLE IF NOT EXISTS missions(seq INTEGER PRIMARY KEY AUTOINCREMENT,"
       " id TEXT UNIQUE NOT NULL, submission_id TEXT UNIQUE, created REAL NOT NULL,"
       " spec TEXT NOT NULL, state TEXT NOT NULL, steps INTEGER NOT NULL DEFAULT 0)",
       "CREATE TABLE IF NOT EXISTS mission_steps(mission_id TEXT NOT NULL,"
       " t INTEGER NOT NULL, record TEXT NOT NULL, PRIMARY KEY(mission_id, t))",
       // Field missions: their log (readings batches, plans, vehicles added, retirements),
       // replayed in order to rebuild them, and every accepted reading (the CSV export).
       "CREATE TABLE IF NOT EXISTS field_events(mission_id TEXT NOT NULL, seq INTEGER NOT NULL,"
       " kind TEXT NOT NULL, body TEXT NOT NULL, PRIMARY KEY(mission_id, seq))",
       "CREATE TABLE IF NOT EXISTS field_readings(mission_id TEXT NOT NULL, vehicle TEXT NOT NULL,"
       " time REAL NOT NULL, lon REAL, lat REAL, row INTEGER NOT NULL, col INTEGER NOT NULL,"
       " value REAL NOT NULL, received REAL NOT NULL, event INTEGER NOT NULL,"
       " PRIMARY KEY(mission_id, vehicle, time))",
       "CREATE TABLE IF NOT EXISTS jobs(seq INTEGER PRIMARY KEY AUTOINCREMENT,"
       " id TEXT UNIQUE NOT NULL, submission_id TEXT UNIQUE, type TEXT NOT NULL,"
       " spec TEXT NOT NULL, state TEXT NOT NULL, reason TEXT, created REAL NOT NULL,"
       " started REAL, finished REAL, done INTEGER NOT NULL DEFAULT 0,"
       " total INTEGER NOT NULL DEFAULT 0, result TEXT)",
       "CREATE TABLE IF NOT EXISTS job_events(seq INTEGER PRIMARY KEY AUTOINCREMENT,"
       " job_id TEXT NOT NULL, kind TEXT NOT NULL, time REAL NOT NULL, body TEXT NOT NULL)",
       "CREATE INDEX IF NOT EXISTS job_events_by_job ON job_events(job_id, kind, seq)",
       "CREATE TABLE IF NOT EXISTS artifacts(seq INTEGER PRIMARY KEY AUTOINCREMENT,"
       " id TEXT UNIQUE NOT NULL, job_id TEXT NOT NULL, name TEXT NOT NULL,"
       " path TEXT NOT NULL, content_type TEXT NOT NULL, bytes INTEGER NOT NULL)"},
      // 1 -> 2: where a job runs, and what the server remembers of a cluster job
      // (jobs/cluster_record.h) to re-attach to it after a restart.
      {"ALTER TABLE jobs ADD COLUMN executor TEXT NOT NULL DEFAULT 'local'",
       "ALTER TABLE jobs ADD COLUMN cluster TEXT"},
      // 2 -> 3: what the runs tables sort, filter and search by. The labels people write
      // (api/run_labels.h) on missions and jobs; a mission's planner, map, policy and mode
      // out of its spec, and its final RMSE and peak error and step times out of its steps,
      // filled in for the missions there are.
      {"ALTER TABLE missions ADD COLUMN name TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN tags TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN notes TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN archived INTEGER NOT NULL DEFAULT 0",
       "ALTER TABLE missions ADD COLUMN mode TEXT NOT NULL DEFAULT 'simulation'",
       "ALTER TABLE missions ADD COLUMN planner TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN map TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN policy TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE missions ADD COLUMN rmse REAL", "ALTER TABLE missions ADD COLUMN peak REAL",
       "ALTER TABLE missions ADD COLUMN first_step REAL",
       "ALTER TABLE missions ADD COLUMN last_step REAL",
       "UPDATE missions SET mode = coalesce(json_extract(spec, '$.mode'), 'simulation'),"
       " planner = coalesce(json_extract(spec, '$.planner'), ''),"
       " policy = coalesce(json_extract(spec, '$.policy'), ''),"
       " map = CASE json_type(spec, '$.map') WHEN 'object'"
       " THEN coalesce(json_extract(spec, '$.map.name'), 'uploaded')"
       " ELSE coalesce(json_extract(spec, '$.map'), '') END",
       "UPDATE missions SET"
       " rmse = (SELECT json_extract(record, '$.metrics.rmse') FROM mission_steps"
       " WHERE mission_id = missions.id AND t = missions.steps),"
       " peak = (SELECT json_extract(record, '$.metrics.wrmse_peaks') FROM mission_steps"
       " WHERE mission_id = missions.id AND t = missions.steps)",
       "ALTER TABLE jobs ADD COLUMN name TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE jobs ADD COLUMN tags TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE jobs ADD COLUMN notes TEXT NOT NULL DEFAULT ''",
       "ALTER TABLE jobs ADD COLUMN archived INTEGER NOT NULL DEFAULT 0"},
  };
  return all;
}

}  // namespace

Result<int> SchemaVersion(Database& db) {
  Result<std::vector<SqlRow>> rows = db.Query("PRAGMA user_version");
  if (!rows.ok()) return rows.status();
  if (rows.value().empty()) return Status::Internal("database: PRAGMA user_version gave no row");
  return static_cast<int>(rows.value()[0].Int(0));
}

Status MigrateSchema(Database& db) {
  static_assert(kSchemaVersion >= 1);
  if (Migrations().size() != static_cast<size_t>(kSchemaVersion))
    return Status::Internal("database: the schema has no migration for every version");
  Result<int> version = SchemaVersion(db);
  if (!version.ok()) return version.status();
  if (version.value() > kSchemaVersion)
    return Status::Conflict("database: schema version " + std::to_string(version.value()) +
                            " was written by a newer Lakewatch (this one knows up to " +
                            std::to_string(kSchemaVersion) +
                            "): run that version, or start with another --data-dir");
  for (int from = version.value(); from < kSchemaVersion; ++from) {
    Status st = db.Transaction([from](Database& d) {
      for (const char* sql : Migrations()[from]) {
        Result<int64_t> r = d.Execute(sql);
        if (!r.ok()) return r.status();
      }
      // PRAGMA takes no parameters; the version is a number this code writes.
      Result<int64_t> r = d.Execute("PRAGMA user_version = " + std::to_string(from + 1));
      return r.ok() ? Status::Ok() : r.status();
    });
    if (!st.ok())
      return st.WithContext("database: migrating the schema from version " + std::to_string(from) +
                            " to " + std::to_string(from + 1));
  }
  return Status::Ok();
}

}  // namespace lakewatch
