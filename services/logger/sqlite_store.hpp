#pragma once
// The run's database (DIR/log.db, SQLite, WAL): one table per topic and per service status, each
// row every field of one sample (dds::fields, generated from the IDL) plus the time of receipt and
// whether validation rejected it. One transaction per batch of samples.
#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "gustguard/dds/fields.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace gustguard::logger {

using Value = std::variant<std::int64_t, double, std::string>;

class Db {
 public:
  // create: open read-write, creating the file if needed (WAL); otherwise read-only.
  Db(const std::string& path, bool create);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  void exec(const std::string& sql);
  void begin();
  void commit();
  sqlite3* get() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  bool in_tx_ = false;
};

class Table {
 public:
  // The table of a sample type: its columns from the type's fields (CREATE TABLE IF NOT EXISTS).
  template <class Msg>
  Table(Db& db, const std::string& name, const Msg& proto) : db_(db), name_(name) {
    std::vector<std::pair<std::string, const char*>> cols;
    dds::fields::visit(proto, [&](const std::string& c, auto v) {
      using T = decltype(v);
      cols.emplace_back(c, std::is_same_v<T, double>        ? "REAL"
                           : std::is_same_v<T, std::string> ? "TEXT"
                                                            : "INTEGER");
    });
    create(cols);
  }
  ~Table();
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  template <class Msg>
  void insert(const Msg& m, std::uint64_t receipt_ns, bool rejected) {
    int i = 1;
    dds::fields::visit(m, [&](const std::string&, auto v) { bind(i++, v); });
    finish_row(i, receipt_ns, rejected);
  }
  void insert_values(const std::vector<Value>& values, std::uint64_t receipt_ns);
  std::uint64_t rows() const { return rows_; }

 private:
  void create(const std::vector<std::pair<std::string, const char*>>& cols);
  void bind(int i, std::int64_t v);
  void bind(int i, double v);  // non-finite -> NULL (SQLite has no NaN)
  void bind(int i, const std::string& v);
  void finish_row(int i, std::uint64_t receipt_ns, bool rejected);

  Db& db_;
  std::string name_;
  sqlite3_stmt* insert_ = nullptr;
  std::uint64_t rows_ = 0;
};

// Every table of the database at db_path as dir/<table>.csv. Returns an exit code (2: no file).
int export_csv(const std::string& db_path, const std::string& dir);

}  // namespace gustguard::logger
