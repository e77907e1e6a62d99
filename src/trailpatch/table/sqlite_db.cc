#include "trailpatch/table/sqlite_db.h"

#include <sqlite3.h>

#include <cstring>
#include <fstream>

#include "trailpatch/util/error.h"

namespace trailpatch {

SqliteStatement::SqliteStatement(sqlite3* db, const std::string& sql, const std::string& file)
    : db_(db), file_(file) {
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
    Fail("cannot prepare '" + sql.substr(0, 60) + "'");
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

void SqliteStatement::Fail(const std::string& what) const {
  ThrowError(file_, what + ": " + sqlite3_errmsg(db_));
}

void SqliteStatement::Bind(int i, double v) {
  if (sqlite3_bind_double(stmt_, i, v) != SQLITE_OK) Fail("bind");
}
void SqliteStatement::Bind(int i, int64_t v) {
  if (sqlite3_bind_int64(stmt_, i, v) != SQLITE_OK) Fail("bind");
}
void SqliteStatement::Bind(int i, const std::string& v) {
  if (sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK)
    Fail("bind");
}
void SqliteStatement::BindNull(int i) {
  if (sqlite3_bind_null(stmt_, i) != SQLITE_OK) Fail("bind");
}

bool SqliteStatement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Fail(rc == SQLITE_FULL ? "disk full" : "cannot read or write the table");
}

void SqliteStatement::Run() {
  Step();
  Reset();
}

void SqliteStatement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool SqliteStatement::Null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
double SqliteStatement::Real(int i) const { return sqlite3_column_double(stmt_, i); }
int64_t SqliteStatement::Int(int i) const { return sqlite3_column_int64(stmt_, i); }
std::string SqliteStatement::Text(int i) const {
  const auto* t = sqlite3_column_text(stmt_, i);
  return t ? std::string(reinterpret_cast<const char*>(t), sqlite3_column_bytes(stmt_, i)) : std::string();
}
int SqliteStatement::columns() const { return sqlite3_column_count(stmt_); }

SqliteDb::SqliteDb(const std::string& path, Mode mode) : path_(path) {
  // A connection is used by one thread at a time: no per-call mutex (4% of a table read).
  const int flags = SQLITE_OPEN_NOMUTEX |
                    (mode == Mode::kReadOnly    ? SQLITE_OPEN_READONLY
                     : mode == Mode::kReadWrite ? SQLITE_OPEN_READWRITE
                                                : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    ThrowError(path, "cannot open the table: " + why);
  }
  sqlite3_busy_timeout(db_, 5000);
}

SqliteDb::~SqliteDb() { sqlite3_close(db_); }

void SqliteDb::Exec(const std::string& sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string why = msg ? msg : sqlite3_errmsg(db_);
    sqlite3_free(msg);
    ThrowError(path_, why);
  }
}

std::optional<std::string> SqliteDb::QueryText(const std::string& sql) {
  SqliteStatement s = Prepare(sql);
  if (!s.Step() || s.Null(0)) return std::nullopt;
  return s.Text(0);
}

std::optional<int64_t> SqliteDb::QueryInt(const std::string& sql) {
  SqliteStatement s = Prepare(sql);
  if (!s.Step() || s.Null(0)) return std::nullopt;
  return s.Int(0);
}

bool SqliteDb::HasTable(const std::string& name) {
  SqliteStatement s = Prepare("SELECT 1 FROM sqlite_master WHERE name = ?1");
  s.Bind(1, name);
  return s.Step();
}

bool IsSqliteFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  return in.gcount() == 16 && std::memcmp(head, "SQLite format 3", 16) == 0;
}

}  // namespace trailpatch
