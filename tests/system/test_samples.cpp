// A malformed sample (non-finite, out of range, another IDL version) is rejected, counted in the
// status and logged; one that cannot even be decoded (a boolean byte of 2, truncated, oversized)
// is dropped, counted per topic and logged; the service goes on.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/dds/testing/raw_writer.hpp"
#include "system_helpers.hpp"

using namespace gg_system;
namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;

TEST(Samples, MalformedStatesAreRejectedAndCounted) {
  if (!have("gustguard-indi")) GTEST_SKIP() << "gustguard-indi is not built yet";
  TempDir tmp("samples");
  const int domain = test_domain(8);
  const fs::path scenario =
      write_scenario(tmp.path(), "samples", "indi_robust_nmpc", 5.0, "  wbar: online\n");
  Child indi({bin("gustguard-indi"), "--scenario", scenario.string(), "--domain",
              std::to_string(domain), "--clock", "realtime"},
             tmp.path() / "indi.log");
  long seq0 = 0;  // first seq of the test samples (after the warm-up)
  {
    ggdds::Participant p(domain, "system-test-samples");
    // indi counts a 1.5 ms deadline on state in realtime, not declared as DDS QoS: any writer
    // matches.
    ggdds::StateWriter w(p, ggdds::topic::kState, ggdds::data_profile(ggdds::Clock::kRealtime));
    ggdds::StatusBoard board(p, {"indi"});
    for (int i = 0; i < 500 && w.matched() < 1; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_GE(w.matched(), 1) << read_file(tmp.path() / "indi.log");
    // In realtime indi's state reader is best effort, and a best-effort reader drops what comes
    // before it has matched the writer from its own side. Warm up with valid samples until its
    // status (once a second) has counted one; the test samples follow.
    long long warm_in = -1;
    for (int i = 0; i < 1000 && warm_in < 1; ++i, ++seq0) {
      msg::State m;
      ggdds::stamp(m.hdr(), seq0, seq0 / 10, seq0 * 0.001);
      ASSERT_TRUE(w.write(m));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      board.poll();
      if (const auto h = board.latest("indi")) warm_in = static_cast<long long>(h->samples_in());
    }
    ASSERT_GE(warm_in, 1) << read_file(tmp.path() / "indi.log");
    // Every warm-up sample indi took by now; the status after the test counts the rest.
    int bad = 0;
    for (long i = 0; i < 30; ++i) {
      const long seq = seq0 + i;
      msg::State m;
      ggdds::stamp(m.hdr(), seq, seq / 10, seq * 0.001);
      if (i == 5) {
        m.x()[1] = std::numeric_limits<double>::quiet_NaN();
        ++bad;
      }
      if (i == 7) {
        m.x()[1] = 1.0e6;
        ++bad;
      }
      if (i == 9) {
        m.x()[0] = std::numeric_limits<double>::infinity();
        ++bad;
      }
      if (i == 11) {
        m.hdr().version(static_cast<uint16_t>(msg::kIdlVersion + 1));
        ++bad;
      }
      ASSERT_TRUE(w.write(m));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // The status comes once a second; wait for one that has seen all 30 test samples (taken
    // counts the rejected ones too).
    long long rejected = -1, in = -1;
    for (int i = 0; i < 100; ++i) {
      board.poll();
      if (const auto h = board.latest("indi")) {
        rejected = static_cast<long long>(h->rejected());
        in = static_cast<long long>(h->samples_in());
        if (in >= warm_in + 30 && rejected >= bad) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_GE(in, warm_in + 30);
    EXPECT_EQ(rejected, bad) << read_file(tmp.path() / "indi.log");
    EXPECT_EQ(indi.wait(0.0), -1) << "indi died: " << read_file(tmp.path() / "indi.log");
  }
  indi.signal(SIGTERM);
  EXPECT_EQ(indi.wait(30.0), 0);
  const std::string log = read_file(tmp.path() / "indi.log");
  EXPECT_NE(log.find("rejected gustguard/state sample seq " + std::to_string(seq0 + 5)),
            std::string::npos)
      << log;
  // As in Services.StopCleanlyOnSigterm: Fast DDS may leave the domain's port files when its
  // participants stop together; remove them.
  remove_orphan_port_files(domain);
  EXPECT_TRUE(orphan_shm_files(domain).empty());
}

namespace {

// Payloads no well-formed writer sends, from a valid sample of Msg: truncated (9 bytes short),
// oversized (64 bytes of zeros appended) and, for types with booleans, the last boolean byte 2.
template <class Msg, class PubSub>
std::vector<std::vector<std::uint8_t>> malformed(bool has_bool) {
  Msg m;
  // seq 0: the NMPC worker's every-n-th filter passes it, so that the worker sees it too.
  if constexpr (requires { m.hdr(); }) {
    ggdds::stamp(m.hdr(), 0, 0, 0.0);
  } else {
    m.health().version(msg::kIdlVersion);
  }
  const std::vector<std::uint8_t> good = ggdds::serialized<PubSub>(m);
  std::vector<std::vector<std::uint8_t>> out;
  out.emplace_back(good.begin(), good.end() - 9);
  out.push_back(good);
  out.back().resize(good.size() + 64, 0);
  if (has_bool) {
    out.push_back(good);
    out.back().back() = 2;
  }
  return out;
}

struct Injection {
  std::string topic, type;
  std::string kind;  // the summary's key for the topic
  int readers;       // matched readers to wait for
  std::vector<std::vector<std::uint8_t>> payloads;
  std::string profile;
};

}  // namespace

// Malformed payloads on every topic, sent to a running lockstep run by a participant of its own:
// every service survives (exit 0), counts them per topic in its status and the logger's summary,
// logs them, and the trajectory equals the in-process run's to the bit.
TEST(Samples, UndecodablePayloadsOnEveryTopicAreCountedAndChangeNothing) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("undecodable");
  // 20 s of simulated time, about 6 s of lockstep wall time: the plant's commands are injected
  // once its reader has matched the injector's writer, and once under ctest -j2 a 5 s run (1.4 s
  // wall) ended before the plant had taken them.
  const fs::path scenario =
      write_scenario(tmp.path(), "undecodable", "indi_robust_nmpc", 20.0, "  wbar: online\n");
  std::string out;
  ASSERT_EQ(run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                    " --out " + (tmp.path() / "sim").string(),
                &out),
            0)
      << out;
  const int domain = test_domain(34);
  const std::string data = ggdds::data_profile(ggdds::Clock::kLockstep);
  std::vector<Injection> inj = {
      {ggdds::topic::kState, "gustguard::msg::State", "state", 3,
       malformed<msg::State, msg::StatePubSubType>(false), data},
      {ggdds::topic::kTruth, "gustguard::msg::Truth", "truth", 1,
       malformed<msg::Truth, msg::TruthPubSubType>(false), data},
      {ggdds::topic::kPlan, "gustguard::msg::Plan", "plan", 2,
       malformed<msg::Plan, msg::PlanPubSubType>(false), data},
      {ggdds::topic::kCommand, "gustguard::msg::Command", "command", 2,
       malformed<msg::Command, msg::CommandPubSubType>(true), data},
      {ggdds::topic::kResidue, "gustguard::msg::Residue", "residue", 2,
       malformed<msg::Residue, msg::ResiduePubSubType>(true), data},
      {ggdds::topic::kBound, "gustguard::msg::Bound", "bound", 2,
       malformed<msg::Bound, msg::BoundPubSubType>(false), data},
      // The plant's status: indi, the worker, the bound monitor and the logger read it.
      {ggdds::status_topic("plant"), "gustguard::msg::PlantStatus", "status", 4,
       malformed<msg::PlantStatus, msg::PlantStatusPubSubType>(false), ggdds::kStatusProfile},
  };
  const fs::path dir = tmp.path() / "dds";
  fs::create_directories(dir / "logs");
  auto start = [&](const std::string& svc) {
    std::vector<std::string> argv = {
        bin("gustguard-" + svc), "--scenario", scenario.string(), "--domain",
        std::to_string(domain),  "--clock",    "lockstep"};
    if (svc == "logger") argv.insert(argv.end(), {"--out", dir.string()});
    return std::make_unique<Child>(argv, dir / "logs" / (svc + ".log"));
  };
  {
    ggdds::Participant p(domain, "system-test-undecodable");
    std::vector<std::unique_ptr<ggdds::RawWriter>> writers;
    for (const auto& i : inj) {
      writers.push_back(std::make_unique<ggdds::RawWriter>(p, i.topic, i.type, i.profile));
    }
    // Sends topic i's payloads once its readers are there; false if they never came.
    auto inject = [&](size_t i) {
      for (int t = 0; t < 3000 && writers[i]->matched() < inj[i].readers; ++t)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (writers[i]->matched() < inj[i].readers) return false;
      for (const auto& payload : inj[i].payloads) {
        if (!writers[i]->write(payload)) return false;
      }
      return writers[i]->wait_acked(std::chrono::milliseconds(5000));
    };
    // The plant last: its start barrier opens the run, so that every other reader holds its
    // payloads before the run begins, and the plant's commands come while it runs.
    std::vector<std::pair<std::string, std::unique_ptr<Child>>> kids;
    for (const char* svc : {"logger", "indi", "nmpc", "bound"}) kids.emplace_back(svc, start(svc));
    for (size_t i = 0; i < inj.size(); ++i) {
      if (inj[i].kind != "command") {
        ASSERT_TRUE(inject(i)) << inj[i].topic << ": " << writers[i]->matched() << " readers of "
                               << inj[i].readers;
      }
    }
    kids.emplace_back("plant", start("plant"));
    for (size_t i = 0; i < inj.size(); ++i) {
      if (inj[i].kind == "command") {
        ASSERT_TRUE(inject(i)) << inj[i].topic;
      }
    }
    for (auto& [svc, kid] : kids) {
      EXPECT_EQ(kid->wait(180.0), 0) << svc << ":\n" << read_file(dir / "logs" / (svc + ".log"));
    }
  }

  // Counted where they were read.
  const nlohmann::json summary = read_json(dir / "summary.json");
  const nlohmann::json& dist = summary.at("distributed");
  auto sent_on = [&](const std::string& kind) {
    for (const auto& i : inj) {
      if (i.kind == kind) return static_cast<long long>(i.payloads.size());
    }
    return 0LL;
  };
  for (const auto& i : inj) {
    EXPECT_EQ(dist.at("undecodable").at(i.kind).get<long long>(), sent_on(i.kind))
        << "logger, " << i.kind;
  }
  const std::map<std::string, std::vector<std::string>> reads = {
      {"plant", {"command"}},
      {"indi", {"state", "plan", "status"}},
      {"nmpc", {"state", "bound", "status"}},
      {"bound", {"residue", "status"}}};
  for (const auto& [svc, kinds] : reads) {
    const nlohmann::json& u = dist.at("services").at(svc).at("undecodable");
    for (const auto& i : inj) {
      const bool reads_it = std::find(kinds.begin(), kinds.end(), i.kind) != kinds.end();
      EXPECT_EQ(u.at(i.kind).get<long long>(), reads_it ? sent_on(i.kind) : 0)
          << svc << ", " << i.kind;
    }
    EXPECT_EQ(
        dist.at("services").at(svc).at("status").at("undecodable_" + kinds[0]).get<long long>(),
        sent_on(kinds[0]))
        << svc << ": the status sample carries the count";
    const std::string log = read_file(dir / "logs" / (svc + ".log"));
    EXPECT_NE(log.find("dropped an undecodable"), std::string::npos) << svc << ":\n" << log;
  }
  EXPECT_NE(
      read_file(dir / "logs" / "plant.log").find("Unexpected byte value in Cdr::deserialize(bool)"),
      std::string::npos);
  // And nothing else changed.
  EXPECT_EQ(dist.at("rejected").get<long long>(), 0);
  const Csv ref = read_csv(tmp.path() / "sim" / "trajectory.csv");
  const Csv dds = read_csv(dir / "trajectory.csv");
  ASSERT_EQ(dds.columns, ref.columns);
  ASSERT_EQ(dds.rows.size(), ref.rows.size());
  for (size_t c = 0; c < ref.columns.size(); ++c) {
    if (ref.columns[c] == "solve_ms") continue;
    for (size_t r = 0; r < ref.rows.size(); ++r) {
      ASSERT_EQ(dds.rows[r][c], ref.rows[r][c]) << ref.columns[c] << ", row " << r;
    }
  }
  remove_orphan_port_files(domain);
}
