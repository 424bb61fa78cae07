// A small RAII layer over the sqlite3 C API: a connection with the pragmas of the results-database contract
// (db/SCHEMA.md), prepared statements with typed binding and NULL-aware column getters, and BEGIN IMMEDIATE
// transactions that roll back unless committed. Every failure is a DbError naming the database file, the
// operation and SQLite's own message and extended result code.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

struct sqlite3;
struct sqlite3_stmt;

namespace runout::db {

/// Any failure of the results database. what() reads "results database PATH: OPERATION: MESSAGE".
class DbError : public std::runtime_error {
 public:
  /// `sqlite_code` is SQLite's extended result code (0 when the failure is ours, not SQLite's).
  DbError(const std::string& path, const std::string& operation, const std::string& message,
          int sqlite_code = 0);
  const std::string& path() const { return path_; }
  int sqlite_code() const { return sqlite_code_; }

 private:
  std::string path_;
  int sqlite_code_;
};

enum class OpenMode {
  create,    // read-write; the file is created if absent (its parent directory must exist)
  existing,  // read-write; the file must exist
  readonly,  // read-only; the file must exist
};

class Statement;

/// Throws a DbError saying what is wrong with `path` for `mode` (a directory, not a regular file, a missing
/// file when it must exist, a missing or non-directory parent when it is to be created); creates nothing.
void check_database_path(const std::filesystem::path& path, OpenMode mode);

/// One open database connection. Applies, in order: busy_timeout=10000 ms, foreign_keys=ON,
/// synchronous=NORMAL and (read-write modes) journal_mode=WAL. Refuses, before anything is created, a path
/// whose parent is missing or is not a directory, a path that is a directory, and a file that is not SQLite.
/// Read-only: a database that this process cannot write (an archive in a read-only directory) is opened
/// immutable (no locks, no -shm file), unless its write-ahead log holds changes an immutable reader would
/// miss.
class Connection {
 public:
  static constexpr int kBusyTimeoutMs = 10000;

  Connection(const std::filesystem::path& path, OpenMode mode);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;

  /// Runs one or more SQL statements that return no rows of interest.
  void exec(const std::string& sql, const std::string& operation = "");
  Statement prepare(const std::string& sql) const;
  /// Rows changed by the last INSERT/UPDATE/DELETE.
  std::int64_t changes() const;
  /// The single integer of a one-row, one-column query (e.g. PRAGMA user_version).
  std::int64_t query_int64(const std::string& sql) const;
  bool in_transaction() const;

  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }
  /// Throws a DbError for `rc` with this connection's current error message.
  [[noreturn]] void fail(const std::string& operation, int rc) const;

 private:
  /// Opens `name` (a path, or a file: URI with SQLITE_OPEN_URI) and applies the pragmas of `mode`.
  void open(const std::string& name, int flags, OpenMode mode);
  void close() noexcept;
  std::string path_;
  sqlite3* db_ = nullptr;
};

/// A prepared statement. Bind indexes start at 1 (SQLite's convention); column indexes start at 0.
class Statement {
 public:
  Statement(const Connection& connection, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;

  template <typename Integer, std::enable_if_t<std::is_integral_v<Integer>, int> = 0>
  Statement& bind(int index, Integer value) {
    return bind_int64(index, static_cast<std::int64_t>(value));
  }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, std::nullptr_t);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    if (value) return bind(index, *value);
    return bind(index, nullptr);
  }
  Statement& bind_int64(int index, std::int64_t value);
  /// Binds `bytes` as a BLOB (bind(std::string_view) binds TEXT).
  Statement& bind_blob(int index, std::string_view bytes);

  /// Advances: true when a row is available, false when the statement is done.
  bool step();
  /// Runs a statement that returns no rows (step until done).
  void run();
  /// Back to the start, keeping the bindings (clear_bindings() drops them).
  void reset();
  void clear_bindings();

  int column_count() const;
  std::string column_name(int column) const;
  bool is_null(int column) const;
  /// These throw a DbError when the column is NULL; the optional_* ones return nullopt.
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  /// A BLOB's bytes (a zero-length BLOB gives "").
  std::string column_blob(int column) const;
  std::optional<std::int64_t> optional_int64(int column) const;
  std::optional<double> optional_double(int column) const;
  std::optional<std::string> optional_text(int column) const;

  const std::string& sql() const { return sql_; }

 private:
  [[noreturn]] void fail(const std::string& operation, int rc) const;
  void require_not_null(int column) const;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
  std::string sql_;
};

/// BEGIN IMMEDIATE (the write lock is taken now, so two writers never deadlock on a lock upgrade; a busy
/// database is waited for up to busy_timeout). Rolled back by the destructor unless commit() succeeded.
class Transaction {
 public:
  explicit Transaction(Connection& connection);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& connection_;
  bool done_ = false;
};

}  // namespace runout::db
