// gustguard-export --mcap RUN_DIR [--out FILE]: RUN_DIR/log.db as RUN_DIR/run.mcap, with the
// channels and JSON schemas gustguard-bridge serves (topic_json.hpp), so that a recorded run
// opens in Foxglove like a live one. Every row validation accepted (sample_rejected = 0) of every
// table that has a channel becomes one message, log and publish time the sample's publish_ns,
// in log-time order. Columns are read by name: a column the logger adds later is left out, a
// channel's column that is missing is an error naming the table and the column.
#include <sqlite3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap_writer.hpp"
#include "topic_json.hpp"

namespace fs = std::filesystem;
namespace f = gustguard::dds::fields;
using gustguard::view::TopicInfo;

namespace {

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Message {
  std::uint64_t log_ns;
  std::uint16_t channel;
  std::string json;
};

std::vector<std::string> tables(sqlite3* db) {
  std::vector<std::string> t;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name", -1, &st,
                     nullptr);
  while (sqlite3_step(st) == SQLITE_ROW)
    t.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  return t;
}

// The accepted rows of t's table, each as the bridge's JSON.
std::uint64_t read_table(sqlite3* db, const std::string& db_path, const TopicInfo& t,
                         std::uint16_t channel, std::vector<Message>& out) {
  sqlite3_stmt* st = nullptr;
  const std::string sql = "SELECT * FROM \"" + t.table + "\" ORDER BY rowid";
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
    throw BadInput(db_path + ": table " + t.table + ": " + sqlite3_errmsg(db));
  const int n = sqlite3_column_count(st);
  auto index_of = [&](std::string_view name) {
    for (int c = 0; c < n; ++c)
      if (name == sqlite3_column_name(st, c)) return c;
    return -1;
  };
  std::vector<int> idx;
  for (const auto& c : t.columns) {
    const int i = index_of(c.name);
    if (i < 0) {
      sqlite3_finalize(st);
      throw BadInput(db_path + ": table " + t.table + ": no column '" + std::string(c.name) +
                     "' (expected every field of " + t.schema_name + ")");
    }
    idx.push_back(i);
  }
  const int rejected = index_of("sample_rejected");
  const int log_time = index_of("publish_ns");
  if (log_time < 0) {
    sqlite3_finalize(st);
    throw BadInput(db_path + ": table " + t.table + ": no column 'publish_ns'");
  }
  std::uint64_t rows = 0;
  std::vector<f::Value> values(t.columns.size());
  while (sqlite3_step(st) == SQLITE_ROW) {
    if (rejected >= 0 && sqlite3_column_int64(st, rejected) != 0) continue;
    for (std::size_t k = 0; k < t.columns.size(); ++k) {
      const int c = idx[k];
      switch (t.columns[k].prim) {
        case f::Prim::kFloat:
        case f::Prim::kDouble:
          // The logger stores a non-finite double as NULL.
          values[k] = sqlite3_column_type(st, c) == SQLITE_NULL
                          ? std::numeric_limits<double>::quiet_NaN()
                          : sqlite3_column_double(st, c);
          break;
        case f::Prim::kChars: {
          const auto* s = sqlite3_column_text(st, c);
          values[k] = std::string(s ? reinterpret_cast<const char*>(s) : "");
          break;
        }
        default:
          values[k] = static_cast<std::int64_t>(sqlite3_column_int64(st, c));
      }
    }
    const auto ns = static_cast<std::uint64_t>(sqlite3_column_int64(st, log_time));
    out.push_back({ns, channel, gustguard::view::encode(t.columns, values)});
    ++rows;
  }
  sqlite3_finalize(st);
  return rows;
}

int export_mcap(const fs::path& run_dir, fs::path out_path) {
  const fs::path db_path = run_dir / "log.db";
  if (!fs::is_regular_file(db_path))
    throw BadInput(db_path.string() + ": no such file (expected a run directory with log.db)");
  if (out_path.empty()) out_path = run_dir / "run.mcap";
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw BadInput(db_path.string() + ": " + why);
  }
  std::vector<Message> messages;
  std::vector<std::pair<const TopicInfo*, std::uint64_t>> done;
  try {
    const auto present = tables(db);
    std::uint16_t ch = 0;
    for (const auto& t : gustguard::view::topics()) {
      if (std::find(present.begin(), present.end(), t.table) == present.end()) continue;
      done.emplace_back(&t, read_table(db, db_path.string(), t, ++ch, messages));
    }
  } catch (...) {
    sqlite3_close(db);
    throw;
  }
  sqlite3_close(db);
  std::stable_sort(messages.begin(), messages.end(),
                   [](const Message& a, const Message& b) { return a.log_ns < b.log_ns; });
  // Written beside, then renamed: a failed export leaves no file that looks complete.
  const fs::path tmp = out_path.string() + ".partial";
  try {
    gustguard::view::McapWriter w(tmp.string(), "", "gustguard-export");
    for (const auto& [t, _] : done) {
      const auto schema = w.add_schema(t->schema_name, "jsonschema", json_schema(*t));
      w.add_channel(schema, t->topic, "json");
    }
    for (const auto& m : messages) w.add_message(m.channel, m.log_ns, m.log_ns, m.json);
    w.close();
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, out_path);
  std::printf("gustguard-export: %s: %zu messages on %zu channels\n", out_path.c_str(),
              messages.size(), done.size());
  for (const auto& [t, n] : done)
    std::printf("  %-26s %8llu\n", t->topic.c_str(), static_cast<unsigned long long>(n));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gustguard-export: a run's log.db as MCAP, the channels of gustguard-bridge"};
  std::string run_dir, out;
  app.add_option("--mcap", run_dir, "RUN_DIR: writes RUN_DIR/run.mcap from RUN_DIR/log.db")
      ->required();
  app.add_option("--out", out, "the MCAP file (default: RUN_DIR/run.mcap)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    return export_mcap(run_dir, out);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "gustguard-export: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gustguard-export: %s\n", e.what());
    return 1;
  }
}
