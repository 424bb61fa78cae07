// The one schema migrator of the results database. The schema version lives in PRAGMA user_version; the
// migrations are numbered SQL steps applied in order, each in its own BEGIN IMMEDIATE transaction that
// re-reads the version (several runners may open a fresh database at once). A database with a newer
// version than this code knows is refused, never downgraded.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "db/sqlite.hpp"

namespace runout::db {

struct Migration {
  int version;          // user_version after this step (1, 2, ...)
  std::string summary;  // one line: what the step adds
  std::string sql;
  /// Run after `sql`, in the same transaction, when the step converts rows (nullptr: schema only).
  std::function<void(Connection&)> convert;
};

/// Every migration this code knows, in order; the last one's version is kSchemaVersion.
const std::vector<Migration>& migrations();
inline constexpr int kSchemaVersion = 3;

int schema_version(const Connection& connection);

/// Brings the database to kSchemaVersion; returns the number of steps applied (0 when already current).
/// Throws DbError for a newer database, or for an SQLite file with tables that is not a runout database.
int migrate(Connection& connection);

/// For read-only use (status, show, report): the database must be at kSchemaVersion exactly.
void require_current_schema(const Connection& connection);

}  // namespace runout::db
