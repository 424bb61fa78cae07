#include "db/sqlite.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <utility>

namespace runout::db {

namespace fs = std::filesystem;

namespace {

std::string describe(const std::string& path, const std::string& operation, const std::string& message,
                     int code) {
  std::string text = "results database " + path + ": ";
  if (!operation.empty()) text += operation + ": ";
  text += message;
  if (code != 0) text += " (SQLite extended code " + std::to_string(code) + ")";
  // SQLite reports a write refused for lack of room (ENOSPC, or EFBIG past a file-size limit) as one of
  // these.
  if ((code & 0xff) == SQLITE_FULL || code == SQLITE_IOERR_WRITE || code == SQLITE_IOERR_SHMSIZE)
    text += ": is the disk full, or a file-size limit reached?";
  return text;
}

}  // namespace

// The checks SQLite would only report as "unable to open database file": done first, so that the error says
// what is wrong with the path and nothing is created.
void check_database_path(const fs::path& path, OpenMode mode) {
  const std::string shown = path.string();
  if (shown.empty()) throw DbError("\"\"", "open", "the database path is empty");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw DbError(shown, "open", "the path is a directory, not a database file");
  if (fs::exists(st)) {
    if (!fs::is_regular_file(st)) throw DbError(shown, "open", "the path is not a regular file");
    return;
  }
  if (mode != OpenMode::create) throw DbError(shown, "open", "no results database at " + shown);
  // The file is to be created: its parent must be an existing, writable directory.
  fs::path parent = path.parent_path();
  if (parent.empty()) parent = ".";
  const fs::file_status pst = fs::status(parent, ec);
  if (!fs::exists(pst)) {
    // Name the first ancestor that is in the way (a regular file where a directory is needed), if any.
    for (fs::path up = parent.parent_path(); !up.empty() && up != up.root_path(); up = up.parent_path()) {
      const fs::file_status ust = fs::status(up, ec);
      if (fs::exists(ust)) {
        if (!fs::is_directory(ust))
          throw DbError(shown, "create", up.string() + " is a regular file, not a directory");
        break;
      }
    }
    throw DbError(shown, "create", "the directory " + parent.string() + " does not exist");
  }
  if (!fs::is_directory(pst)) throw DbError(shown, "create", parent.string() + " is not a directory");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    throw DbError(shown, "create",
                  "the directory " + parent.string() + " is not writable: " + std::strerror(errno));
}

DbError::DbError(const std::string& path, const std::string& operation, const std::string& message,
                 int sqlite_code)
    : std::runtime_error(describe(path, operation, message, sqlite_code)),
      path_(path),
      sqlite_code_(sqlite_code) {}

// ---- Connection ----------------------------------------------------------------------------------------

namespace {

/// "file:" URI of `path` for sqlite3_open_v2 with SQLITE_OPEN_URI: every byte outside the unreserved set is
/// percent-encoded ('?', '#', '%' and non-ASCII bytes would otherwise end or change the path).
std::string file_uri(const fs::path& path) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string uri = "file:";
  for (const unsigned char c : fs::absolute(path).string()) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '_' || c == '-' || c == '~')
      uri += static_cast<char>(c);
    else
      uri += {'%', kHex[c >> 4], kHex[c & 15]};
  }
  return uri;
}

/// Whether this process could write the database and its directory (the WAL index, the -shm file, is created
/// beside the database even by a reader).
bool writable_here(const fs::path& path) {
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  return ::access(path.c_str(), W_OK) == 0 && ::access(dir.c_str(), W_OK | X_OK) == 0;
}

}  // namespace

Connection::Connection(const fs::path& path, OpenMode mode) : path_(path.string()) {
  check_database_path(path, mode);
  int flags = SQLITE_OPEN_NOMUTEX;  // a connection is used by one thread
  switch (mode) {
    case OpenMode::create:
      flags |= SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
      break;
    case OpenMode::existing:
      flags |= SQLITE_OPEN_READWRITE;
      break;
    case OpenMode::readonly:
      flags |= SQLITE_OPEN_READONLY;
      break;
  }
  if (mode != OpenMode::readonly) {
    open(path_, flags, mode);
    return;
  }
  // A reader of a WAL database still writes its -shm index beside it, so an archived database in a read-only
  // directory (or a read-only file) cannot be opened the usual way. Such a database is opened immutable: no
  // locks, no -shm. That is safe only when nobody writes it and nothing is left in its write-ahead log, which
  // an immutable reader would not see.
  if (writable_here(path)) {
    try {
      open(path_, flags, mode);
      return;
    } catch (const DbError& e) {
      const int primary = e.sqlite_code() & 0xff;
      if (primary != SQLITE_READONLY && primary != SQLITE_CANTOPEN) throw;
    }
  }
  std::error_code ec;
  const fs::path wal = path_ + "-wal";
  if (fs::exists(wal, ec) && fs::file_size(wal, ec) > 0)
    throw DbError(
        path_, "open",
        "it cannot be written here (read-only file or directory) and its write-ahead log " + wal.string() +
            " holds changes not yet in the database file: copy both to a writable place to read them");
  open(file_uri(path) + "?mode=ro&immutable=1", flags | SQLITE_OPEN_URI, mode);
}

void Connection::open(const std::string& name, int flags, OpenMode mode) {
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    const int code = db_ ? sqlite3_extended_errcode(db_) : rc;
    close();
    throw DbError(path_, "open", message, code);
  }
  sqlite3_extended_result_codes(db_, 1);
  try {
    // Waiting for locks comes first: another process may be creating or migrating this file right now
    // (two runners started together), and without the timeout the header read below fails with BUSY.
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    // The header is read before any pragma can write: a file that is not SQLite is refused untouched.
    const int check = sqlite3_exec(db_, "PRAGMA schema_version", nullptr, nullptr, nullptr);
    if (check == SQLITE_NOTADB)
      throw DbError(path_, "open", "the file is not an SQLite database", sqlite3_extended_errcode(db_));
    if (check != SQLITE_OK) fail("open", check);
    exec("PRAGMA foreign_keys=ON", "configure");
    exec("PRAGMA synchronous=NORMAL", "configure");
    if (mode != OpenMode::readonly) {
      // Persistent once set; a no-op when the file is already in WAL mode.
      Statement wal(*this, "PRAGMA journal_mode=WAL");
      if (!wal.step() || wal.column_text(0) != "wal")
        throw DbError(path_, "configure", "cannot switch the database to WAL journal mode");
    }
  } catch (...) {
    close();
    throw;
  }
}

Connection::~Connection() { close(); }

Connection::Connection(Connection&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

void Connection::close() noexcept {
  // sqlite3_close_v2 defers the close until every statement is finalized (statements are RAII too).
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

void Connection::fail(const std::string& operation, int rc) const {
  if (!db_) throw DbError(path_, operation, sqlite3_errstr(rc), rc);
  const int code = sqlite3_extended_errcode(db_);
  throw DbError(path_, operation, sqlite3_errmsg(db_), code != 0 ? code : rc);
}

void Connection::exec(const std::string& sql, const std::string& operation) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return;
  const std::string text = message ? message : sqlite3_errstr(rc);
  sqlite3_free(message);
  throw DbError(path_, operation.empty() ? sql : operation, text, sqlite3_extended_errcode(db_));
}

Statement Connection::prepare(const std::string& sql) const { return Statement(*this, sql); }

std::int64_t Connection::changes() const { return sqlite3_changes64(db_); }

std::int64_t Connection::query_int64(const std::string& sql) const {
  Statement s(*this, sql);
  if (!s.step()) throw DbError(path_, sql, "the query returned no row");
  return s.column_int64(0);
}

bool Connection::in_transaction() const { return db_ && sqlite3_get_autocommit(db_) == 0; }

// ---- Statement -----------------------------------------------------------------------------------------

Statement::Statement(const Connection& connection, const std::string& sql)
    : db_(connection.handle()), path_(connection.path()), sql_(sql) {
  const int rc = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK) fail("prepare", rc);
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(std::exchange(other.stmt_, nullptr)),
      path_(std::move(other.path_)),
      sql_(std::move(other.sql_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (stmt_) sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = std::exchange(other.stmt_, nullptr);
    path_ = std::move(other.path_);
    sql_ = std::move(other.sql_);
  }
  return *this;
}

void Statement::fail(const std::string& operation, int rc) const {
  const int code = db_ ? sqlite3_extended_errcode(db_) : rc;
  const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  throw DbError(path_, operation + " [" + sql_ + "]", message, code != 0 ? code : rc);
}

Statement& Statement::bind_int64(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK) fail("bind " + std::to_string(index), rc);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK) fail("bind " + std::to_string(index), rc);
  return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
  const int rc = sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK) fail("bind " + std::to_string(index), rc);
  return *this;
}

Statement& Statement::bind_blob(int index, std::string_view bytes) {
  const int rc = sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) fail("bind " + std::to_string(index), rc);
  return *this;
}

Statement& Statement::bind(int index, std::nullptr_t) {
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK) fail("bind " + std::to_string(index), rc);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail("step", rc);
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() { sqlite3_reset(stmt_); }

void Statement::clear_bindings() { sqlite3_clear_bindings(stmt_); }

int Statement::column_count() const { return sqlite3_column_count(stmt_); }

std::string Statement::column_name(int column) const {
  const char* name = sqlite3_column_name(stmt_, column);
  return name ? name : "";
}

bool Statement::is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

void Statement::require_not_null(int column) const {
  if (is_null(column))
    throw DbError(path_, "read [" + sql_ + "]", "column " + column_name(column) + " is NULL");
}

std::int64_t Statement::column_int64(int column) const {
  require_not_null(column);
  return sqlite3_column_int64(stmt_, column);
}

double Statement::column_double(int column) const {
  require_not_null(column);
  return sqlite3_column_double(stmt_, column);
}

std::string Statement::column_text(int column) const {
  require_not_null(column);
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  const int bytes = sqlite3_column_bytes(stmt_, column);
  return text ? std::string(text, static_cast<std::size_t>(bytes)) : std::string();
}

std::string Statement::column_blob(int column) const {
  require_not_null(column);
  const auto* bytes = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
  const int size = sqlite3_column_bytes(stmt_, column);
  return bytes ? std::string(bytes, static_cast<std::size_t>(size)) : std::string();
}

std::optional<std::int64_t> Statement::optional_int64(int column) const {
  if (is_null(column)) return std::nullopt;
  return sqlite3_column_int64(stmt_, column);
}

std::optional<double> Statement::optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return sqlite3_column_double(stmt_, column);
}

std::optional<std::string> Statement::optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_text(column);
}

// ---- Transaction ---------------------------------------------------------------------------------------

Transaction::Transaction(Connection& connection) : connection_(connection) {
  connection_.exec("BEGIN IMMEDIATE", "begin a write transaction");
}

Transaction::~Transaction() {
  // An error such as SQLITE_FULL may already have rolled the transaction back: only roll back if open.
  if (!done_ && connection_.in_transaction())
    sqlite3_exec(connection_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  connection_.exec("COMMIT", "commit");
  done_ = true;
}

}  // namespace runout::db
