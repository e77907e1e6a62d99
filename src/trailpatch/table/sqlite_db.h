// A thin RAII layer over SQLite's C API (libsqlite3): a database, prepared statements and
// transactions. Every error throws Error naming the file and SQLite's message.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace trailpatch {

class SqliteStatement {
 public:
  SqliteStatement(sqlite3* db, const std::string& sql, const std::string& file);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  // Parameters are 1-based, as in SQLite.
  void Bind(int i, double v);
  void Bind(int i, int64_t v);
  void Bind(int i, const std::string& v);
  void BindNull(int i);
  bool Step();   // True while there is a row; false when done.
  void Run();    // Step once (an INSERT) and reset.
  void Reset();

  // Columns are 0-based. Null() says whether the column of this row is NULL.
  bool Null(int i) const;
  double Real(int i) const;
  int64_t Int(int i) const;
  std::string Text(int i) const;
  int columns() const;

 private:
  [[noreturn]] void Fail(const std::string& what) const;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string file_;
};

// One thread at a time per connection (opened without SQLite's per-call mutex).
class SqliteDb {
 public:
  enum class Mode { kReadOnly, kReadWrite, kCreate };
  SqliteDb(const std::string& path, Mode mode);
  ~SqliteDb();
  SqliteDb(const SqliteDb&) = delete;
  SqliteDb& operator=(const SqliteDb&) = delete;

  void Exec(const std::string& sql);
  SqliteStatement Prepare(const std::string& sql) { return SqliteStatement(db_, sql, path_); }
  // The one value of a query returning one row and column, or none when it returns no row.
  std::optional<std::string> QueryText(const std::string& sql);
  std::optional<int64_t> QueryInt(const std::string& sql);
  bool HasTable(const std::string& name);
  const std::string& path() const { return path_; }
  sqlite3* handle() { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

// True when the file starts with SQLite's header ("SQLite format 3").
bool IsSqliteFile(const std::string& path);

}  // namespace trailpatch
