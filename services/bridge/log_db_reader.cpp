#include "log_db_reader.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>

namespace gustguard::view {

namespace f = gustguard::dds::fields;

LogDb::LogDb(const std::string& run_dir) : path_(run_dir + "/log.db") {
  if (!std::filesystem::is_regular_file(path_))
    throw BadRunDir(path_ + ": no such file (expected a run directory with log.db)");
  if (sqlite3_open_v2(path_.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw BadRunDir(path_ + ": " + why);
  }
}

LogDb::~LogDb() { sqlite3_close(db_); }

std::vector<const TopicInfo*> LogDb::present() const {
  std::vector<std::string> names;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_, "SELECT name FROM sqlite_master WHERE type='table'", -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW)
    names.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  std::vector<const TopicInfo*> out;
  for (const auto& t : topics())
    if (std::find(names.begin(), names.end(), t.table) != names.end()) out.push_back(&t);
  return out;
}

LogDb::Cursor::Cursor(const LogDb& db, const TopicInfo& t, const std::string& order) : t_(t) {
  const std::string sql = "SELECT * FROM \"" + t.table + "\" ORDER BY " + order;
  if (sqlite3_prepare_v2(db.db_, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK)
    throw BadRunDir(db.path_ + ": table " + t.table + ": " + sqlite3_errmsg(db.db_));
  const int n = sqlite3_column_count(st_);
  auto index_of = [&](std::string_view name) {
    for (int c = 0; c < n; ++c)
      if (name == sqlite3_column_name(st_, c)) return c;
    return -1;
  };
  for (const auto& c : t.columns) {
    const int i = index_of(c.name);
    if (i < 0) {
      sqlite3_finalize(st_);
      st_ = nullptr;
      throw BadRunDir(db.path_ + ": table " + t.table + ": no column '" + std::string(c.name) +
                      "' (expected every field of " + t.schema_name + ")");
    }
    idx_.push_back(i);
  }
  rejected_ = index_of("sample_rejected");
  log_time_ = index_of("publish_ns");
  if (log_time_ < 0) {
    sqlite3_finalize(st_);
    st_ = nullptr;
    throw BadRunDir(db.path_ + ": table " + t.table + ": no column 'publish_ns'");
  }
}

LogDb::Cursor::~Cursor() { sqlite3_finalize(st_); }

bool LogDb::Cursor::next(LogMessage* out) {
  std::vector<f::Value> values(t_.columns.size());
  while (sqlite3_step(st_) == SQLITE_ROW) {
    if (rejected_ >= 0 && sqlite3_column_int64(st_, rejected_) != 0) continue;
    for (std::size_t k = 0; k < t_.columns.size(); ++k) {
      const int c = idx_[k];
      switch (t_.columns[k].prim) {
        case f::Prim::kFloat:
        case f::Prim::kDouble:
          // The logger stores a non-finite double as NULL.
          values[k] = sqlite3_column_type(st_, c) == SQLITE_NULL
                          ? std::numeric_limits<double>::quiet_NaN()
                          : sqlite3_column_double(st_, c);
          break;
        case f::Prim::kChars: {
          const auto* s = sqlite3_column_text(st_, c);
          values[k] = std::string(s ? reinterpret_cast<const char*>(s) : "");
          break;
        }
        default:
          values[k] = static_cast<std::int64_t>(sqlite3_column_int64(st_, c));
      }
    }
    out->log_ns = static_cast<std::uint64_t>(sqlite3_column_int64(st_, log_time_));
    out->topic = &t_;
    out->json = encode(t_.columns, values);
    return true;
  }
  return false;
}

LogDb::Merged::Merged(const LogDb& db) {
  for (const TopicInfo* t : db.present()) {
    cursors_.push_back(std::make_unique<Cursor>(db, *t, "publish_ns, rowid"));
    heads_.emplace_back();
    has_.push_back(cursors_.back()->next(&heads_.back()));
  }
}

bool LogDb::Merged::next(LogMessage* out) {
  // A dozen tables: the smallest head by a scan.
  std::size_t best = heads_.size();
  for (std::size_t i = 0; i < heads_.size(); ++i) {
    if (has_[i] && (best == heads_.size() || heads_[i].log_ns < heads_[best].log_ns)) best = i;
  }
  if (best == heads_.size()) return false;
  *out = std::move(heads_[best]);
  has_[best] = cursors_[best]->next(&heads_[best]);
  return true;
}

}  // namespace gustguard::view
