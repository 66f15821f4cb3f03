#pragma once
// A run's log.db read back as the bridge's messages (topic_json.hpp): every row validation
// accepted (sample_rejected = 0) of each table that has a channel, as the JSON the bridge sends
// live. Shared by gustguard-export (log.db -> MCAP) and gustguard-bridge --replay (a recorded
// run served as if live). Columns are read by name: a column the logger adds later is left out,
// a channel's column that is missing is an error naming the table and the column (BadRunDir).
#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "topic_json.hpp"

namespace gustguard::view {

struct BadRunDir : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct LogMessage {
  std::uint64_t log_ns = 0;  // the sample's publish_ns
  const TopicInfo* topic = nullptr;
  std::string json;
};

class LogDb {
 public:
  // Opens RUN_DIR/log.db read-only (BadRunDir naming the file when it is not there).
  explicit LogDb(const std::string& run_dir);
  ~LogDb();
  LogDb(const LogDb&) = delete;
  LogDb& operator=(const LogDb&) = delete;
  const std::string& path() const { return path_; }
  // The channels of topics() whose table is in the file, in topics()' order.
  std::vector<const TopicInfo*> present() const;

  // One table's accepted rows, in `order` (an SQL ORDER BY list), one message at a time.
  class Cursor {
   public:
    Cursor(const LogDb& db, const TopicInfo& t, const std::string& order);
    ~Cursor();
    Cursor(const Cursor&) = delete;
    Cursor& operator=(const Cursor&) = delete;
    bool next(LogMessage* out);

   private:
    const TopicInfo& t_;
    sqlite3_stmt* st_ = nullptr;
    std::vector<int> idx_;
    int rejected_ = -1, log_time_ = -1;
  };

  // Every present table's messages merged into log-time order (ties: topics()' order), reading
  // each table sorted by SQLite, so a run of any length is replayed in constant memory.
  class Merged {
   public:
    explicit Merged(const LogDb& db);
    bool next(LogMessage* out);

   private:
    std::vector<std::unique_ptr<Cursor>> cursors_;
    std::vector<LogMessage> heads_;
    std::vector<bool> has_;
  };

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace gustguard::view
