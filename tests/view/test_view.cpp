// The view with real clients (docs/viewing.md): @foxglove/ws-protocol's FoxgloveClient against
// gustguard-bridge during a lockstep run (channels, schemas, values against trajectory.csv),
// @mcap/core reading gustguard-export's MCAP file (every accepted row of log.db, equal), and the
// bridge's page in headless Chromium during a realtime run (charts hold data, a screenshot, the
// latency from a state's publication to its point on the chart).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "system_helpers.hpp"

using namespace gg_system;
using nlohmann::json;

namespace {

constexpr int kSlotWs = 36, kSlotMcap = 37, kSlotPage = 38, kSlotRate = 39;  // test_domain() slots

// node, with the npm packages of deploy/view/setup.sh on NODE_PATH; empty (and *why) if not.
std::string node_or_why(std::string* why) {
  std::string out;
  if (run("command -v node", &out) != 0) {
    *why = "no node (deploy/install-deps.sh installs nodejs and npm)";
    return "";
  }
  const std::string node = out.substr(0, out.find('\n'));
  std::string setup;
  const int rc =
      run("bash " + source_path("deploy/view/setup.sh") + " " + GUSTGUARD_BINARY_DIR, &setup);
  if (rc != 0) {
    *why = "deploy/view/setup.sh could not install the npm packages (exit " + std::to_string(rc) +
           "): " + setup;
    return "";
  }
  setenv("NODE_PATH", (std::string(GUSTGUARD_BINARY_DIR) + "/view/node_modules").c_str(), 1);
  return node;
}

std::vector<json> read_jsonl(const fs::path& p) {
  std::vector<json> v;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(json::parse(line));
  return v;
}

// The bridge's address from DIR/logs/bridge.log, once it listens (empty after timeout_s).
std::string bridge_url(const fs::path& run_dir, double timeout_s, const char* scheme = "ws") {
  const std::regex re(std::string(scheme) + "://127\\.0\\.0\\.1:[0-9]+/?");
  for (int i = 0; i < static_cast<int>(timeout_s * 20); ++i) {
    const std::string log = read_file(run_dir / "logs" / "bridge.log");
    std::smatch m;
    if (std::regex_search(log, m, re)) return m.str();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return "";
}

std::vector<std::string> launch_argv(const fs::path& scenario, const fs::path& out, int domain) {
  return {"/bin/bash",  source_path("deploy/launch.sh"),
          "--scenario", scenario.string(),
          "--out",      out.string(),
          "--domain",   std::to_string(domain),
          "--bin",      std::string(GUSTGUARD_BINARY_DIR) + "/bin"};
}

const std::vector<std::string> kTopics = {
    "gustguard/state",          "gustguard/truth",        "gustguard/plan",
    "gustguard/command",        "gustguard/residue",      "gustguard/bound",
    "gustguard/estimate",       "gustguard/status/plant", "gustguard/status/indi",
    "gustguard/status/nmpc",    "gustguard/status/bound", "gustguard/status/logger",
    "gustguard/status/standby", "gustguard/gust_report",  "gustguard/status/gustsensor"};

}  // namespace

// A Foxglove client connected during a lockstep run sees one channel per topic and per service
// status, each JSON with a JSON Schema, and the states and truths it receives equal
// trajectory.csv's rows of their seq.
TEST(View, FoxgloveClientSeesTheRunAsTrajectoryCsvHasIt) {
  std::string why;
  const std::string node = node_or_why(&why);
  if (node.empty()) GTEST_SKIP() << why;
  TempDir tmp("view-ws");
  const fs::path run_dir = tmp.path() / "run";
  auto argv = launch_argv(source_path("deploy/scenarios/indi_robust_nmpc_online_g4.yaml"), run_dir,
                          test_domain(kSlotWs));
  argv.insert(argv.end(), {"--view", "0"});
  Child launch(argv, tmp.path() / "launch.log");
  const std::string url = bridge_url(run_dir, 20.0);
  ASSERT_FALSE(url.empty()) << read_file(tmp.path() / "launch.log")
                            << read_file(run_dir / "logs" / "bridge.log");
  Child client({node, source_path("tests/view/ws_record.cjs"), url,
                (tmp.path() / "ws.jsonl").string(), "120"},
               tmp.path() / "client.log");
  ASSERT_EQ(launch.wait(240.0), 0) << read_file(tmp.path() / "launch.log");
  // launch.sh stops the bridge at the end, which closes the connection: the client's exit 0.
  ASSERT_EQ(client.wait(60.0), 0) << read_file(tmp.path() / "client.log");

  const auto lines = read_jsonl(tmp.path() / "ws.jsonl");
  ASSERT_FALSE(lines.empty());
  const json& head = lines[0];
  EXPECT_EQ(head["serverInfo"]["name"], "gustguard-bridge");
  std::vector<std::string> topics;
  std::set<std::uint64_t> ids;
  for (const auto& ch : head["channels"]) {
    topics.push_back(ch["topic"]);
    ids.insert(ch["id"].get<std::uint64_t>());
    EXPECT_EQ(ch["encoding"], "json") << ch["topic"];
    EXPECT_EQ(ch["schemaEncoding"], "jsonschema") << ch["topic"];
    const json schema = json::parse(ch["schema"].get<std::string>());
    EXPECT_EQ(schema["type"], "object") << ch["topic"];
    EXPECT_EQ(schema["title"], ch["schemaName"]) << ch["topic"];
    EXPECT_TRUE(schema["properties"].contains("publish_ns")) << ch["topic"];
  }
  EXPECT_EQ(topics, kTopics);
  EXPECT_EQ(ids.size(), kTopics.size()) << "channel ids are not distinct";
  // The state's schema names every field of the IDL's State, flattened as the logger does.
  const json state_schema = json::parse(head["channels"][0]["schema"].get<std::string>());
  std::vector<std::string> props;
  for (const auto& [k, v] : state_schema["properties"].items()) props.push_back(k);
  const std::vector<std::string> want = {"alpha",      "alphadot", "beta",       "flags",
                                         "h",          "hdot",     "publish_ns", "seq",
                                         "sim_time_s", "tick",     "version"};
  EXPECT_EQ(props, want);  // nlohmann's object keys are sorted
  EXPECT_EQ(state_schema["properties"]["seq"]["type"], "integer");
  EXPECT_EQ(state_schema["properties"]["alpha"]["type"], "number");

  const Csv traj = read_csv(run_dir / "trajectory.csv");
  ASSERT_GT(traj.rows.size(), 4000u);
  const auto col = [&](const std::string& n) {
    const auto it = std::find(traj.columns.begin(), traj.columns.end(), n);
    return static_cast<std::size_t>(it - traj.columns.begin());
  };
  std::map<std::string, long> n;
  long last_seq = -1, first_seq = -1, compared = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string topic = lines[i]["topic"];
    ++n[topic];
    if (topic != "gustguard/state" && topic != "gustguard/truth") continue;
    const json d = json::parse(lines[i]["data"].get<std::string>());
    EXPECT_EQ(lines[i]["log_time_ns"].get<std::string>(),
              std::to_string(d["publish_ns"].get<std::uint64_t>()));
    const long seq = d["seq"];
    ASSERT_GE(seq, 0);
    ASSERT_LT(seq, static_cast<long>(traj.rows.size()));
    const auto& row = traj.rows[static_cast<std::size_t>(seq)];
    EXPECT_NEAR(row[col("t")], d["sim_time_s"].get<double>(), 1e-9) << "seq " << seq;
    // The scenario has no sensor noise: the measured state is the true one.
    for (const char* x : {"h", "alpha", "hdot", "alphadot", "beta"})
      EXPECT_EQ(d[x].get<double>(), row[col(x)]) << topic << " seq " << seq << " " << x;
    if (topic == "gustguard/truth") {
      EXPECT_EQ(d["beta_c"].get<double>(), row[col("beta_c")]) << "seq " << seq;
      EXPECT_EQ(d["gust_mps"].get<double>(), row[col("gust")]) << "seq " << seq;
    } else {
      EXPECT_GT(seq, last_seq) << "states out of order or twice";
      if (first_seq < 0) first_seq = seq;
      last_seq = seq;
    }
    ++compared;
  }
  // The client connects while the services start, so it sees the run from about its first
  // sample (measured: all 5001); from the first state it got on, best effort may lose a few
  // on a loaded machine, not more than 5 %, and the run's last state arrives.
  EXPECT_EQ(last_seq, 5000);
  EXPECT_GE(n["gustguard/state"], 1000) << "from seq " << first_seq;
  EXPECT_GE(static_cast<double>(n["gustguard/state"]), 0.95 * (last_seq - first_seq + 1))
      << "states " << first_seq << ".." << last_seq;
  for (const char* t : {"gustguard/truth", "gustguard/plan", "gustguard/command",
                        "gustguard/residue", "gustguard/bound"})
    EXPECT_GT(n[t], 0) << t;
  for (const char* s : {"plant", "indi", "nmpc", "bound"})
    EXPECT_GT(n[std::string("gustguard/status/") + s], 0) << s;
  std::cout << "states " << n["gustguard/state"] << " (seq " << first_seq << ".." << last_seq
            << "), truths " << n["gustguard/truth"] << ", compared " << compared << "\n";
}

// gustguard-export --mcap: the MCAP file holds every row of log.db validation accepted, one
// channel per table with the bridge's schema, read back equal by @mcap/core (indexed and stream
// readers).
TEST(View, RecordedRunHoldsEveryAcceptedRowAsMcapAndReplayed) {
  std::string why;
  const std::string node = node_or_why(&why);
  if (node.empty()) GTEST_SKIP() << why;
  TempDir tmp("view-mcap");
  const fs::path run_dir = tmp.path() / "run";
  Child launch(launch_argv(source_path("deploy/scenarios/indi_robust_nmpc_online_g4.yaml"), run_dir,
                           test_domain(kSlotMcap)),
               tmp.path() / "launch.log");
  ASSERT_EQ(launch.wait(240.0), 0) << read_file(tmp.path() / "launch.log");
  std::string out;
  ASSERT_EQ(run(bin("gustguard-export") + " --mcap " + run_dir.string(), &out), 0) << out;
  ASSERT_TRUE(fs::exists(run_dir / "run.mcap")) << out;
  ASSERT_EQ(run(node + " " + source_path("tests/view/mcap_dump.cjs") + " " +
                    (run_dir / "run.mcap").string() + " " + (tmp.path() / "dump.jsonl").string(),
                &out),
            0)
      << out;
  const auto lines = read_jsonl(tmp.path() / "dump.jsonl");
  ASSERT_FALSE(lines.empty());
  const json& head = lines[0];

  // log.db: each table's accepted rows, by publish_ns, every column by name.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((run_dir / "log.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  struct Table {
    std::map<std::uint64_t, std::map<std::string, json>> rows;  // by publish_ns
    long count = 0;
  };
  std::map<std::string, Table> tables;  // by topic
  for (const auto& ch : head["channels"]) {
    const std::string topic = ch["topic"];
    std::string table = topic.substr(std::string("gustguard/").size());
    if (table.rfind("status/", 0) == 0) table = "status_" + table.substr(7);
    sqlite3_stmt* st = nullptr;
    const std::string sql = "SELECT * FROM \"" + table + "\" WHERE sample_rejected = 0";
    ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << table;
    Table& t = tables[topic];
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::map<std::string, json> row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const std::string name = sqlite3_column_name(st, c);
        switch (sqlite3_column_type(st, c)) {
          case SQLITE_INTEGER:
            row[name] = static_cast<std::int64_t>(sqlite3_column_int64(st, c));
            break;
          case SQLITE_FLOAT:
            row[name] = sqlite3_column_double(st, c);
            break;
          case SQLITE_NULL:
            row[name] = nullptr;
            break;
          default:
            row[name] = std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, c)));
        }
      }
      const auto ns = static_cast<std::uint64_t>(row["publish_ns"].get<std::int64_t>());
      EXPECT_TRUE(t.rows.emplace(ns, std::move(row)).second) << table << ": publish_ns twice";
      ++t.count;
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  // Every table of log.db with a channel has one in the file.
  for (const char* t :
       {"gustguard/state", "gustguard/truth", "gustguard/plan", "gustguard/command",
        "gustguard/residue", "gustguard/bound", "gustguard/status/plant", "gustguard/status/indi"})
    EXPECT_TRUE(tables.count(t)) << t;
  EXPECT_EQ(tables["gustguard/state"].count, 5001);

  std::map<std::string, long> seen;
  std::uint64_t last_log = 0;
  long values = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string topic = lines[i]["topic"];
    ++seen[topic];
    const auto log_ns = std::stoull(lines[i]["log_time_ns"].get<std::string>());
    EXPECT_GE(log_ns, last_log) << "messages out of log-time order";
    last_log = log_ns;
    const json d = json::parse(lines[i]["data"].get<std::string>());
    ASSERT_EQ(d["publish_ns"].get<std::uint64_t>(), log_ns) << topic;
    const auto it = tables[topic].rows.find(log_ns);
    ASSERT_NE(it, tables[topic].rows.end()) << topic << ": no row of publish_ns " << log_ns;
    for (const auto& [k, v] : d.items()) {
      const auto c = it->second.find(k);
      ASSERT_NE(c, it->second.end()) << topic << ": no column " << k;
      if (v.is_boolean()) {
        EXPECT_EQ(c->second.get<std::int64_t>(), v.get<bool>() ? 1 : 0) << topic << " " << k;
      } else if (v.is_number_unsigned() && c->second.is_number_integer()) {
        EXPECT_EQ(static_cast<std::uint64_t>(c->second.get<std::int64_t>()), v.get<std::uint64_t>())
            << topic << " " << k;
      } else if (v.is_number_integer()) {
        EXPECT_EQ(c->second.get<std::int64_t>(), v.get<std::int64_t>()) << topic << " " << k;
      } else if (v.is_number_float()) {
        // A REAL column holding an integral value reads back as one from SQLite's double.
        EXPECT_EQ(c->second.get<double>(), v.get<double>()) << topic << " " << k;
      } else {
        EXPECT_EQ(c->second, v) << topic << " " << k;
      }
      ++values;
    }
    // Every column but the logger's own two is in the message.
    EXPECT_EQ(d.size() + 2, it->second.size()) << topic;
  }
  for (const auto& [topic, t] : tables) {
    EXPECT_EQ(seen[topic], t.count) << topic;
    EXPECT_EQ(head["statistics"]["channelMessageCounts"][topic].get<std::string>(),
              std::to_string(t.count))
        << topic;
    EXPECT_EQ(head["stream_counts"].value(topic, 0L), t.count) << topic;
  }
  std::cout << lines.size() - 1 << " messages, " << values << " values compared\n";

  // The same run replayed by the bridge (--replay, 50 times as fast): each channel advertised
  // and every accepted row received by a Foxglove client, each message as the file has it.
  Child bridge({bin("gustguard-bridge"), "--replay", run_dir.string(), "--speed", "50", "--once",
                "--port", "0"},
               tmp.path() / "replay.log");
  std::string url;
  for (int i = 0; i < 100 && url.empty(); ++i) {
    const std::string log = read_file(tmp.path() / "replay.log");
    const auto at = log.find("ws://");
    if (at != std::string::npos) url = log.substr(at, log.find(' ', at) - at);
    if (url.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(url.empty()) << read_file(tmp.path() / "replay.log");
  ASSERT_EQ(run(node + " " + source_path("tests/view/ws_record.cjs") + " " + url + " " +
                    (tmp.path() / "replay.jsonl").string() + " 120",
                &out),
            0)
      << out << read_file(tmp.path() / "replay.log");
  EXPECT_EQ(bridge.wait(30.0), 0) << read_file(tmp.path() / "replay.log");
  const auto replayed = read_jsonl(tmp.path() / "replay.jsonl");
  ASSERT_FALSE(replayed.empty());
  EXPECT_EQ(replayed[0]["channels"].size(), tables.size());
  std::map<std::string, long> got;
  for (std::size_t i = 1; i < replayed.size(); ++i) {
    const std::string topic = replayed[i]["topic"];
    ++got[topic];
    const json d = json::parse(replayed[i]["data"].get<std::string>());
    const auto it = tables[topic].rows.find(d["publish_ns"].get<std::uint64_t>());
    ASSERT_NE(it, tables[topic].rows.end()) << topic;
    if (topic == "gustguard/state") {
      EXPECT_EQ(d["alpha"].get<double>(), it->second.at("alpha").get<double>());
    }
  }
  for (const auto& [topic, t] : tables) {
    EXPECT_EQ(got[topic], t.count) << topic << " replayed";
  }
}

// A run directory without log.db is refused with the file named (exit 2).
TEST(View, ExportNamesAMissingLogDb) {
  TempDir tmp("view-export");
  std::string out;
  EXPECT_EQ(run(bin("gustguard-export") + " --mcap " + tmp.path().string(), &out), 2) << out;
  EXPECT_NE(out.find((tmp.path() / "log.db").string()), std::string::npos) << out;
  EXPECT_NE(out.find("no such file"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(tmp.path() / "run.mcap"));
}

// The bridge's page in headless Chromium during a realtime run: every chart fills, the status
// table lists the services, no error on the page; saves a screenshot (GG_VIEW_SCREENSHOT names
// where, else it stays in the test's directory, kept with GG_KEEP_TEST_DIRS) and prints the
// latency from a state's publication to its drawing on the chart (a figure, not an assertion:
// docs/benchmarks.md).
TEST(View, PageChartsALiveRun) {
  std::string why;
  const std::string node = node_or_why(&why);
  if (node.empty()) GTEST_SKIP() << why;
  const char* chromium = std::getenv("GG_CHROMIUM");
  const std::string browser = chromium ? chromium : "/usr/bin/chromium";
  if (access(browser.c_str(), X_OK) != 0)
    GTEST_SKIP() << "no " << browser << " (deploy/install-deps.sh installs chromium)";
  TempDir tmp("view-page");
  // The headline scenario, long enough for the browser to start, fill its charts and leave
  // before the run ends (a page that loses its bridge logs its attempts to reconnect).
  std::string scenario = read_file(source_path("deploy/scenarios/indi_robust_nmpc_online_g4.yaml"));
  const auto d = scenario.find("duration_s: 5.0");
  ASSERT_NE(d, std::string::npos);
  scenario.replace(d, 15, "duration_s: 30.0");
  const fs::path scenario_path = tmp.path() / "page.yaml";
  std::ofstream(scenario_path) << scenario;
  const fs::path run_dir = tmp.path() / "run";
  auto argv = launch_argv(scenario_path, run_dir, test_domain(kSlotPage));
  // --no-rt: a test shares the machine; the page's latency is measured as it is.
  argv.insert(argv.end(), {"--clock", "realtime", "--no-rt", "--view", "0"});
  Child launch(argv, tmp.path() / "launch.log");
  const std::string url = bridge_url(run_dir, 20.0, "http");
  ASSERT_FALSE(url.empty()) << read_file(tmp.path() / "launch.log");
  const char* shot_env = std::getenv("GG_VIEW_SCREENSHOT");
  const fs::path shot = shot_env ? fs::path(shot_env) : tmp.path() / "page.png";
  std::string out;
  const int rc = run(node + " " + source_path("tests/view/page_check.cjs") + " " + url + " " +
                         shot.string() + " " + (tmp.path() / "page.json").string() + " 30",
                     &out);
  EXPECT_EQ(launch.wait(240.0), 0) << read_file(tmp.path() / "launch.log");
  ASSERT_EQ(rc, 0) << out;
  const json page = read_json(tmp.path() / "page.json");
  EXPECT_TRUE(page["filled"]) << page.dump(1);
  EXPECT_TRUE(page["errors"].empty()) << page["errors"].dump(1);
  for (const char* chart : {"pitch", "plunge", "flap", "plan", "wbar"})
    EXPECT_GT(page["points"].value(chart, 0), 30) << chart;
  EXPECT_GE(page["status_rows"].get<int>(), 4) << "plant, indi, nmpc, bound at least";
  EXPECT_GT(page["latency_ms"]["n"].get<int>(), 0);
  EXPECT_GT(fs::file_size(shot), 10000u) << shot;
  std::cout << "page: " << page["points"].dump()
            << "\npublication to chart [ms]: " << page["latency_ms"].dump()
            << "\npublication to the page's handler [ms]: " << page["arrival_ms"].dump()
            << "\none redraw [ms]: " << page["draw_ms"].dump() << "\nscreenshot: " << shot << "\n";
}

// --max-rate-hz TOPIC=R (through launch.sh's GUSTGUARD_VIEW_ARGS): that channel at most R
// messages a second of wall clock, the run's last sample included; the others at full rate.
TEST(View, BridgeCapsAChannelsRateOnRequest) {
  std::string why;
  const std::string node = node_or_why(&why);
  if (node.empty()) GTEST_SKIP() << why;
  TempDir tmp("view-rate");
  const fs::path run_dir = tmp.path() / "run";
  auto argv = launch_argv(source_path("deploy/scenarios/indi_robust_nmpc_online_g4.yaml"), run_dir,
                          test_domain(kSlotRate));
  argv.insert(argv.end(), {"--view", "0"});
  setenv("GUSTGUARD_VIEW_ARGS", "--max-rate-hz gustguard/state=20", 1);
  Child launch(argv, tmp.path() / "launch.log");
  unsetenv("GUSTGUARD_VIEW_ARGS");
  const std::string url = bridge_url(run_dir, 20.0);
  ASSERT_FALSE(url.empty()) << read_file(tmp.path() / "launch.log");
  Child client({node, source_path("tests/view/ws_record.cjs"), url,
                (tmp.path() / "ws.jsonl").string(), "120"},
               tmp.path() / "client.log");
  ASSERT_EQ(launch.wait(240.0), 0) << read_file(tmp.path() / "launch.log");
  ASSERT_EQ(client.wait(60.0), 0) << read_file(tmp.path() / "client.log");
  const auto lines = read_jsonl(tmp.path() / "ws.jsonl");
  long states = 0, truths = 0;
  bool last_state = false;
  std::uint64_t first_ns = 0, last_ns = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const json d = json::parse(lines[i]["data"].get<std::string>());
    if (lines[i]["topic"] == "gustguard/truth") {
      ++truths;
      const auto ns = d["publish_ns"].get<std::uint64_t>();
      if (first_ns == 0) first_ns = ns;
      last_ns = ns;
    }
    if (lines[i]["topic"] == "gustguard/state") {
      ++states;
      last_state = last_state || (d["flags"].get<int>() & 1) != 0;
    }
  }
  const double wall_s = 1e-9 * static_cast<double>(last_ns - first_ns);
  EXPECT_GT(truths, 4000) << "the truth is not capped";
  EXPECT_TRUE(last_state) << "the run's last state goes through";
  EXPECT_GE(states, 2);
  // At most one per 50 ms of the run's wall time, the first and the last besides.
  EXPECT_LE(states, static_cast<long>(20.0 * wall_s) + 3) << wall_s << " s";
  std::cout << states << " states and " << truths << " truths over " << wall_s << " s\n";
}

// launch.sh --view with a port that is none, or in a --secure run: refused before anything
// starts (exit 2, the option named), nothing written.
TEST(View, LaunchRefusesAViewItCannotStart) {
  TempDir tmp("view-bad");
  const std::string base = "/bin/bash " + source_path("deploy/launch.sh") + " --scenario " +
                           source_path("deploy/scenarios/openloop_g1.yaml") + " --bin " +
                           GUSTGUARD_BINARY_DIR + "/bin --out " + (tmp.path() / "run").string();
  std::string out;
  EXPECT_EQ(run(base + " --view 70000", &out), 2) << out;
  EXPECT_NE(out.find("--view takes a TCP port"), std::string::npos) << out;
  EXPECT_EQ(run(base + " --view --secure", &out), 2) << out;
  EXPECT_NE(out.find("--view: the bridge has no identity"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(tmp.path() / "run"));
}

// gustguard-bridge's own options: refused while the command line is parsed (exit 2, named),
// before any DDS entity or socket exists.
TEST(View, BridgeRefusesBadOptions) {
  const std::string b = bin("gustguard-bridge") + " --domain 0 --port 0";
  std::string out;
  EXPECT_EQ(run(b + " --max-rate-hz gustguard/nothing=5", &out), 2) << out;
  EXPECT_NE(out.find("no topic 'gustguard/nothing'"), std::string::npos) << out;
  EXPECT_EQ(run(b + " --max-rate-hz 0", &out), 2) << out;
  EXPECT_NE(out.find("R > 0"), std::string::npos) << out;
  EXPECT_EQ(run(b + " --address 127.0.0", &out), 2) << out;
  EXPECT_NE(out.find("--address"), std::string::npos) << out;
  EXPECT_EQ(run(b + " --port 70000", &out), 2) << out;
  EXPECT_NE(out.find("--port"), std::string::npos) << out;
}
