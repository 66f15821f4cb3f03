#pragma once
// The run's database (DIR/log.db, SQLite, WAL): one table per topic and per service status, each
// row every field of one sample (dds::fields, generated from the IDL) plus the time of receipt and
// whether validation rejected it. One transaction per batch of samples.
#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "gustguard/dds/io/fields.hpp"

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
  // The first row of a query's result (empty if none).
  std::vector<Value> row(const std::string& sql);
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

// The rows of a table in the order they were written, column by column (a restarted logger reads
// its run back: LoggerService, --append).
class Rows {
 public:
  // Rows of `table` (none if it does not exist); `where` is an SQL condition or empty, `order`
  // the ORDER BY terms.
  Rows(Db& db, const std::string& table, const std::string& where = "",
       const std::string& order = "rowid");
  ~Rows();
  Rows(const Rows&) = delete;
  Rows& operator=(const Rows&) = delete;
  bool next();
  int columns() const;
  std::string name(int c) const;
  Value value(int c) const;  // NULL (a non-finite double) reads as NaN

 private:
  sqlite3_stmt* st_ = nullptr;
};

// Reads every row of `table` that validation accepted into a Msg (dds::fields::visit_mut, the
// columns in the order Table wrote them) and calls f(msg, receipt_ns). Returns the rows read.
// The current row of `rows` (a table Table wrote) into *m; returns its receipt stamp [ns].
template <class Msg>
std::uint64_t decode(const Rows& rows, Msg* m) {
  int c = 0;
  dds::fields::visit_mut(
      *m, [&](const std::string&, auto& field) { dds::fields::assign(field, rows.value(c++)); });
  const Value rx = rows.value(c);
  return static_cast<std::uint64_t>(
      std::holds_alternative<std::int64_t>(rx) ? std::get<std::int64_t>(rx) : 0);
}

template <class Msg, class F>
std::uint64_t read_samples(Db& db, const std::string& table, F f) {
  Rows rows(db, table, "sample_rejected = 0");
  std::uint64_t n = 0;
  while (rows.next()) {
    Msg m;
    const std::uint64_t rx = decode(rows, &m);
    f(m, rx);
    ++n;
  }
  return n;
}

// Every table of the database at db_path as dir/<table>.csv. Returns an exit code (2: no file).
int export_csv(const std::string& db_path, const std::string& dir);

}  // namespace gustguard::logger
