// gustguard-export --mcap RUN_DIR [--out FILE]: RUN_DIR/log.db as RUN_DIR/run.mcap, with the
// channels and JSON schemas gustguard-bridge serves (topic_json.hpp), so that a recorded run
// opens in Foxglove like a live one. Every row validation accepted (sample_rejected = 0) of every
// table that has a channel becomes one message, log and publish time the sample's publish_ns,
// in log-time order. Columns are read by name: a column the logger adds later is left out, a
// channel's column that is missing is an error naming the table and the column.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "log_db_reader.hpp"
#include "mcap_writer.hpp"
#include "topic_json.hpp"

namespace fs = std::filesystem;
using gustguard::view::TopicInfo;

namespace {

int export_mcap(const fs::path& run_dir, fs::path out_path) {
  const gustguard::view::LogDb db(run_dir.string());
  if (out_path.empty()) out_path = run_dir / "run.mcap";
  // Each table in the order it was received, then all by log time (ties: the channels' order).
  std::vector<gustguard::view::LogMessage> messages;
  std::vector<std::pair<const TopicInfo*, std::uint64_t>> done;
  for (const TopicInfo* t : db.present()) {
    gustguard::view::LogDb::Cursor rows(db, *t, "rowid");
    std::uint64_t n = 0;
    for (gustguard::view::LogMessage m; rows.next(&m); ++n) messages.push_back(std::move(m));
    done.emplace_back(t, n);
  }
  std::stable_sort(messages.begin(), messages.end(),
                   [](const auto& a, const auto& b) { return a.log_ns < b.log_ns; });
  // Written beside, then renamed: a failed export leaves no file that looks complete.
  const fs::path tmp = out_path.string() + ".partial";
  try {
    gustguard::view::McapWriter w(tmp.string(), "", "gustguard-export");
    std::map<const TopicInfo*, std::uint16_t> channel;
    for (const auto& [t, _] : done) {
      const auto schema = w.add_schema(t->schema_name, "jsonschema", json_schema(*t));
      channel[t] = w.add_channel(schema, t->topic, "json");
    }
    for (const auto& m : messages) w.add_message(channel.at(m.topic), m.log_ns, m.log_ns, m.json);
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
  } catch (const gustguard::view::BadRunDir& e) {
    std::fprintf(stderr, "gustguard-export: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gustguard-export: %s\n", e.what());
    return 1;
  }
}
