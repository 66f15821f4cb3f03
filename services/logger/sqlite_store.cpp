#include "sqlite_store.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace gustguard::logger {

Db::Db(const std::string& path, bool create) {
  const int flags = create ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string e = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("cannot open " + path + ": " + e);
  }
  if (create) {
    // 16 KiB pages: a plan row (about 1.4 KB) left a third of each 4 KiB page empty; 16 KiB
    // pages make log.db 13 % smaller (decision 0021). No effect on an existing file.
    exec("PRAGMA page_size=16384");
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=NORMAL");
  }
}

Db::~Db() {
  if (in_tx_) exec("COMMIT");
  sqlite3_close(db_);
}

void Db::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err ? err : "?";
    sqlite3_free(err);
    throw std::runtime_error("sqlite: " + e + " in: " + sql.substr(0, 200));
  }
}

std::vector<Value> Db::row(const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  std::vector<Value> out;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    sqlite3_finalize(st);
    throw std::runtime_error("sqlite: " + std::string(sqlite3_errmsg(db_)) + " in: " + sql);
  }
  if (sqlite3_step(st) == SQLITE_ROW) {
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      switch (sqlite3_column_type(st, c)) {
        case SQLITE_INTEGER:
          out.emplace_back(static_cast<std::int64_t>(sqlite3_column_int64(st, c)));
          break;
        case SQLITE_FLOAT:
          out.emplace_back(sqlite3_column_double(st, c));
          break;
        case SQLITE_NULL:
          out.emplace_back(std::numeric_limits<double>::quiet_NaN());
          break;
        default:
          out.emplace_back(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, c))));
      }
    }
  }
  sqlite3_finalize(st);
  return out;
}

void Db::begin() {
  if (!in_tx_) exec("BEGIN");
  in_tx_ = true;
}

void Db::commit() {
  if (in_tx_) exec("COMMIT");
  in_tx_ = false;
}

void Table::create(const std::vector<std::pair<std::string, const char*>>& cols) {
  std::string defs, marks;
  for (const auto& [name, type] : cols) {
    defs += "\"" + name + "\" " + type + ", ";
    marks += "?,";
  }
  defs += "receipt_ns INTEGER, sample_rejected INTEGER";
  marks += "?,?";
  db_.exec("CREATE TABLE IF NOT EXISTS \"" + name_ + "\" (" + defs + ")");
  const std::string sql = "INSERT INTO \"" + name_ + "\" VALUES (" + marks + ")";
  if (sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &insert_, nullptr) != SQLITE_OK) {
    throw std::runtime_error("sqlite: " + std::string(sqlite3_errmsg(db_.get())));
  }
}

Table::~Table() { sqlite3_finalize(insert_); }

void Table::bind(int i, std::int64_t v) { sqlite3_bind_int64(insert_, i, v); }

void Table::bind(int i, double v) {
  if (std::isfinite(v))
    sqlite3_bind_double(insert_, i, v);
  else
    sqlite3_bind_null(insert_, i);
}

void Table::bind(int i, const std::string& v) {
  sqlite3_bind_text(insert_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}

void Table::finish_row(int i, std::uint64_t receipt_ns, bool rejected) {
  sqlite3_bind_int64(insert_, i++, static_cast<sqlite3_int64>(receipt_ns));
  sqlite3_bind_int64(insert_, i++, rejected ? 1 : 0);
  if (sqlite3_step(insert_) != SQLITE_DONE) {
    throw std::runtime_error("sqlite insert into " + name_ + ": " + sqlite3_errmsg(db_.get()));
  }
  sqlite3_reset(insert_);
  ++rows_;
}

void Table::insert_values(const std::vector<Value>& values, std::uint64_t receipt_ns) {
  int i = 1;
  for (const auto& v : values) std::visit([&](const auto& x) { bind(i++, x); }, v);
  finish_row(i, receipt_ns, false);
}

Rows::Rows(Db& db, const std::string& table, const std::string& where, const std::string& order) {
  const std::string sql = "SELECT * FROM \"" + table + "\"" +
                          (where.empty() ? std::string() : " WHERE " + where) + " ORDER BY " +
                          order;
  if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) {
    sqlite3_finalize(st_);
    st_ = nullptr;
  }
}

Rows::~Rows() { sqlite3_finalize(st_); }

bool Rows::next() { return st_ != nullptr && sqlite3_step(st_) == SQLITE_ROW; }

int Rows::columns() const { return st_ ? sqlite3_column_count(st_) : 0; }

std::string Rows::name(int c) const { return sqlite3_column_name(st_, c); }

Value Rows::value(int c) const {
  switch (sqlite3_column_type(st_, c)) {
    case SQLITE_INTEGER:
      return static_cast<std::int64_t>(sqlite3_column_int64(st_, c));
    case SQLITE_FLOAT:
      return sqlite3_column_double(st_, c);
    case SQLITE_NULL:
      return std::numeric_limits<double>::quiet_NaN();
    default:
      return std::string(reinterpret_cast<const char*>(sqlite3_column_text(st_, c)));
  }
}

int export_csv(const std::string& db_path, const std::string& dir) {
  if (!std::filesystem::exists(db_path)) {
    spdlog::error("no database {}", db_path);
    return 2;
  }
  std::filesystem::create_directories(dir);
  Db db(db_path, false);
  std::vector<std::string> tables;
  {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db.get(), "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name",
                       -1, &st, nullptr);
    while (sqlite3_step(st) == SQLITE_ROW) {
      tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
    }
    sqlite3_finalize(st);
  }
  for (const auto& t : tables) {
    sqlite3_stmt* st = nullptr;
    const std::string sql = "SELECT * FROM \"" + t + "\" ORDER BY rowid";
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &st, nullptr) != SQLITE_OK) continue;
    const std::string path = dir + "/" + t + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot write " + path);
    const int nc = sqlite3_column_count(st);
    for (int c = 0; c < nc; ++c) std::fprintf(f, "%s%s", c ? "," : "", sqlite3_column_name(st, c));
    std::fputc('\n', f);
    long rows = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < nc; ++c) {
        if (c) std::fputc(',', f);
        switch (sqlite3_column_type(st, c)) {
          case SQLITE_INTEGER:
            std::fprintf(f, "%lld", static_cast<long long>(sqlite3_column_int64(st, c)));
            break;
          case SQLITE_FLOAT:
            std::fprintf(f, "%.17g", sqlite3_column_double(st, c));
            break;
          case SQLITE_NULL:
            std::fputs("nan", f);
            break;
          default: {
            std::string s(reinterpret_cast<const char*>(sqlite3_column_text(st, c)));
            std::fprintf(f, "\"%s\"", s.c_str());
          }
        }
      }
      std::fputc('\n', f);
      ++rows;
    }
    sqlite3_finalize(st);
    std::fclose(f);
    spdlog::info("{}: {} rows", path, rows);
  }
  return 0;
}

}  // namespace gustguard::logger
