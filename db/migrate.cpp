#include "db/migrate.hpp"

#include "db/fluid_grid.hpp"
#include "db/grain_set.hpp"
#include "db/run_files.hpp"

namespace runout::db {

namespace {

// Version 1: the schema of db/SCHEMA.md (the contract shared by db/, campaigns/ and report/).
const char* kVersion1 = R"sql(
CREATE TABLE studies (
  name              TEXT PRIMARY KEY,
  description       TEXT NOT NULL,
  definition_json   TEXT NOT NULL,
  definition_sha256 TEXT NOT NULL,
  registered_at     TEXT NOT NULL,
  updated_at        TEXT NOT NULL
) STRICT;

CREATE TABLE runs (
  id              TEXT PRIMARY KEY,
  case_json       TEXT NOT NULL,
  status          TEXT NOT NULL CHECK (status IN ('pending','running','done','failed','not_available')),
  claimed_by      TEXT,
  lease_expires   REAL,
  attempts        INTEGER NOT NULL DEFAULT 0,
  code_commit     TEXT,
  code_dirty      INTEGER,
  runout_version  TEXT,
  exit_status     INTEGER,
  error           TEXT,
  started_at      TEXT,
  finished_at     TEXT,
  wall_s          REAL,
  provenance_json TEXT,
  run_dir         TEXT
) STRICT;

CREATE TABLE study_runs (
  study       TEXT NOT NULL REFERENCES studies(name) ON DELETE CASCADE,
  run_id      TEXT NOT NULL REFERENCES runs(id),
  position    INTEGER NOT NULL,
  labels_json TEXT NOT NULL,
  PRIMARY KEY (study, run_id)
) STRICT;
CREATE INDEX study_runs_by_run ON study_runs(run_id);

CREATE TABLE run_attempts (
  run_id      TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  attempt     INTEGER NOT NULL,
  runner      TEXT NOT NULL,
  reason      TEXT NOT NULL,
  started_at  TEXT NOT NULL,
  finished_at TEXT,
  outcome     TEXT,
  PRIMARY KEY (run_id, attempt)
) STRICT;

CREATE TABLE metrics (
  run_id      TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name        TEXT NOT NULL,
  value       REAL,
  text_value  TEXT,
  unit        TEXT NOT NULL,
  description TEXT NOT NULL,
  PRIMARY KEY (run_id, name)
) STRICT;

CREATE TABLE series (
  run_id  TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  name    TEXT NOT NULL,
  t_tau_c REAL NOT NULL,
  value   REAL NOT NULL,
  PRIMARY KEY (run_id, name, t_tau_c)
) STRICT, WITHOUT ROWID;

CREATE TABLE profiles (
  run_id           TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_tau_c          REAL NOT NULL,
  from_final_state INTEGER NOT NULL,
  x_m              REAL NOT NULL,
  h_m              REAL NOT NULL,
  PRIMARY KEY (run_id, t_tau_c, x_m)
) STRICT, WITHOUT ROWID;

CREATE VIEW study_run_labels AS
  SELECT sr.study, sr.position, r.id AS run_id, r.status, r.code_commit,
         json_extract(r.case_json, '$.volume_cm3')   AS volume_cm3,
         json_extract(r.case_json, '$.aspect_ratio') AS aspect_ratio,
         json_extract(r.case_json, '$.fluid')        AS fluid,
         json_extract(r.case_json, '$.seed')         AS seed,
         json_extract(r.case_json, '$.grains.scale') AS grain_scale
  FROM study_runs sr JOIN runs r ON r.id = sr.run_id;
)sql";

// Version 2: the snapshots behind the paper's Figures 2, 8 and 9, at the profile times (docs/METRICS.md):
// every grain (position, radius, speed) and, for a submerged run, the fluid velocity block-averaged onto a
// coarse grid. Runs ingested before version 2 simply have none.
const char* const kVersion2 = R"sql(
CREATE TABLE grain_snapshots (
  run_id    TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_tau_c   REAL NOT NULL,
  grain     INTEGER NOT NULL,
  x_m       REAL NOT NULL,
  y_m       REAL NOT NULL,
  r_m       REAL NOT NULL,
  speed_m_s REAL NOT NULL,
  PRIMARY KEY (run_id, t_tau_c, grain)
) STRICT, WITHOUT ROWID;

CREATE TABLE fluid_snapshots (
  run_id         TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_tau_c        REAL NOT NULL,
  x_m            REAL NOT NULL,
  y_m            REAL NOT NULL,
  ux_m_s         REAL NOT NULL,
  uy_m_s         REAL NOT NULL,
  fluid_fraction REAL NOT NULL,
  PRIMARY KEY (run_id, t_tau_c, y_m, x_m)
) STRICT, WITHOUT ROWID;
)sql";

// Version 3: the snapshots compact (db/fluid_grid.hpp, db/grain_set.hpp): one row per run and time with
// the values as float32 (ids int32) BLOBs, 4 bytes a value, instead of one row per fluid block or grain
// (~125 bytes with its key). The version 2 rows are converted (convert_snapshots) and their tables dropped.
const char* const kVersion3 = R"sql(
CREATE TABLE fluid_snapshot_grids (
  run_id         TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_tau_c        REAL NOT NULL,
  nx             INTEGER NOT NULL CHECK (nx >= 1),
  ny             INTEGER NOT NULL CHECK (ny >= 1),
  x0_m           REAL NOT NULL,
  y0_m           REAL NOT NULL,
  dx_m           REAL NOT NULL CHECK (dx_m >= 0),
  dy_m           REAL NOT NULL CHECK (dy_m >= 0),
  ux_m_s         BLOB NOT NULL CHECK (length(ux_m_s) = 4 * nx * ny),
  uy_m_s         BLOB NOT NULL CHECK (length(uy_m_s) = 4 * nx * ny),
  fluid_fraction BLOB NOT NULL CHECK (length(fluid_fraction) = 4 * nx * ny),
  PRIMARY KEY (run_id, t_tau_c)
) STRICT;

CREATE TABLE grain_snapshot_sets (
  run_id    TEXT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  t_tau_c   REAL NOT NULL,
  n         INTEGER NOT NULL CHECK (n >= 0),
  grain     BLOB NOT NULL CHECK (length(grain) = 4 * n),
  x_m       BLOB NOT NULL CHECK (length(x_m) = 4 * n),
  y_m       BLOB NOT NULL CHECK (length(y_m) = 4 * n),
  r_m       BLOB NOT NULL CHECK (length(r_m) = 4 * n),
  speed_m_s BLOB NOT NULL CHECK (length(speed_m_s) = 4 * n),
  PRIMARY KEY (run_id, t_tau_c)
) STRICT;
)sql";

/// Version 2's grain_snapshots rows, one run at a time, as sets into grain_snapshot_sets.
void convert_grain_rows(Connection& connection) {
  Statement rows = connection.prepare(
      "SELECT run_id, t_tau_c, grain, x_m, y_m, r_m, speed_m_s FROM grain_snapshots ORDER BY run_id");
  std::string run_id;
  std::vector<GrainSnapshotPoint> points;
  const auto flush = [&] {
    if (points.empty()) return;
    try {
      for (const GrainSnapshotSet& set : grain_sets_from_points(points, "grain_snapshots of run " + run_id))
        insert_grain_snapshot(connection, run_id, set);
    } catch (const IngestError& e) {
      throw DbError(connection.path(), "migrate to schema version 3", e.what());
    }
    points.clear();
  };
  while (rows.step()) {
    const std::string id = rows.column_text(0);
    if (id != run_id) flush();
    run_id = id;
    points.push_back({rows.column_double(1), rows.column_int64(2), rows.column_double(3),
                      rows.column_double(4), rows.column_double(5), rows.column_double(6)});
  }
  flush();
}

/// Version 2's fluid_snapshots rows, one (run, time) at a time, as grids into fluid_snapshot_grids.
void convert_fluid_rows(Connection& connection) {
  Statement rows = connection.prepare(
      "SELECT run_id, t_tau_c, x_m, y_m, ux_m_s, uy_m_s, fluid_fraction FROM fluid_snapshots "
      "ORDER BY run_id, t_tau_c");
  std::string run_id;
  std::vector<FluidSnapshotPoint> points;
  const auto flush = [&] {
    if (points.empty()) return;
    const std::string shown =
        "fluid_snapshots of run " + run_id + " at t_tau_c " + std::to_string(points.front().t_tau_c);
    try {
      insert_fluid_snapshot(connection, run_id, fluid_grid_from_points(points, shown));
    } catch (const IngestError& e) {
      throw DbError(connection.path(), "migrate to schema version 3", e.what());
    }
    points.clear();
  };
  while (rows.step()) {
    const std::string id = rows.column_text(0);
    const double t = rows.column_double(1);
    if (id != run_id || (!points.empty() && t != points.front().t_tau_c)) flush();
    run_id = id;
    points.push_back({t, rows.column_double(2), rows.column_double(3), rows.column_double(4),
                      rows.column_double(5), rows.column_double(6)});
  }
  flush();
}

/// Version 2's rows converted, then the old tables dropped.
void convert_snapshots(Connection& connection) {
  convert_grain_rows(connection);  // their statements are finalised before the tables are dropped
  convert_fluid_rows(connection);
  connection.exec("DROP TABLE grain_snapshots; DROP TABLE fluid_snapshots", "migrate to schema version 3");
}

std::string too_new(int found) {
  return "the database schema is version " + std::to_string(found) +
         ", newer than this runout understands (version " + std::to_string(kSchemaVersion) +
         "): use the runout that wrote it or a newer one";
}

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> steps = {
      {1, "studies, runs, study_runs, run_attempts, metrics, series, profiles; view study_run_labels",
       kVersion1, nullptr},
      {2, "grain_snapshots, fluid_snapshots (Figures 2, 8, 9)", kVersion2, nullptr},
      {3,
       "grain_snapshot_sets, fluid_snapshot_grids: the snapshots as float32 arrays, one row per run and time",
       kVersion3, convert_snapshots},
  };
  return steps;
}

int schema_version(const Connection& connection) {
  return static_cast<int>(connection.query_int64("PRAGMA user_version"));
}

int migrate(Connection& connection) {
  const int found = schema_version(connection);
  if (found > kSchemaVersion) throw DbError(connection.path(), "open", too_new(found));
  if (found == kSchemaVersion) return 0;  // the common case takes no write lock
  int applied = 0;
  for (const Migration& step : migrations()) {
    Transaction tx(connection);
    // Re-read under the write lock: another process may have migrated since we looked.
    const int version = schema_version(connection);
    if (version > kSchemaVersion) throw DbError(connection.path(), "open", too_new(version));
    if (version == 0 && step.version == 1 &&
        connection.query_int64("SELECT count(*) FROM sqlite_schema WHERE name NOT LIKE 'sqlite_%'") > 0)
      throw DbError(connection.path(), "open",
                    "an SQLite database with tables but schema version 0: not a runout results database");
    if (version >= step.version) continue;
    connection.exec(step.sql, "migrate to schema version " + std::to_string(step.version));
    if (step.convert) step.convert(connection);
    connection.exec("PRAGMA user_version = " + std::to_string(step.version),
                    "migrate to schema version " + std::to_string(step.version));
    tx.commit();
    ++applied;
  }
  return applied;
}

void require_current_schema(const Connection& connection) {
  const int version = schema_version(connection);
  if (version > kSchemaVersion) throw DbError(connection.path(), "open", too_new(version));
  if (version == 0)
    throw DbError(connection.path(), "open", "not a runout results database (schema version 0, no tables)");
  if (version < kSchemaVersion)
    throw DbError(connection.path(), "open",
                  "schema version " + std::to_string(version) + " is older than this runout's (" +
                      std::to_string(kSchemaVersion) + "): `runout migrate --db " + connection.path() +
                      "` brings it up to date");
}

}  // namespace runout::db
