// Link faults of a realtime run whose NMPC worker is "on another host" (namespace b; plant,
// indi, bound and logger in a), with gustguard-linkem on the veth between them:
//   - the link cut for 0.2 s one second into the run, then restored: the run completes, every
//     sample logged on a's side is there, the cut shows in the emulator's counts (of a's packets
//     to b; b sends only in answer to them), in indi's plan
//     deadline misses and in fallback ticks during the cut, and the LCO is gone by the end;
//   - 5 % of the packets lost, both ways, for the whole run: the run completes, the logger holds
//     every plan the worker published (reliable repair), the LCO is gone.
// What each did is printed (docs/latency.md, "Link faults"). Root and `ip netns` needed
// (GTEST_SKIP otherwise). RUN_SERIAL.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "netns.hpp"
#include "system_helpers.hpp"

using namespace gg_system;

namespace {

constexpr double kRunS = 4.0;  // [s] simulated (realtime: wall) duration

struct LinkRun {
  int rc = -1;
  nlohmann::json summary, stats;
  fs::path dir;
  std::string launch_log;
};

std::string prerequisites() {
  for (const char* exe :
       {"gustguard-indi", "gustguard-nmpc", "gustguard-bound", "gustguard-linkem"}) {
    if (!have(exe)) return std::string(exe) + " is not built yet";
  }
  return netns_unavailable();
}

std::string make_profile(const fs::path& file, const std::string& args) {
  std::string out;
  const int rc =
      run(source_path("deploy/qos/make-multihost.sh") + " " + args + " > " + file.string(), &out);
  return rc == 0 ? "" : "make-multihost.sh " + args + ": " + out;
}

// A realtime run of the headline scheme with the worker in b, the emulator on the veth with
// `linkem_args`; `during(em, plant_log)` runs once the plant has passed its start barrier.
LinkRun realtime_across_link(const TempDir& tmp, const NetnsPair& net, int slot,
                             const std::vector<std::string>& linkem_args,
                             const std::function<void(LinkEmulator&)>& during) {
  LinkRun r;
  const fs::path scenario =
      write_scenario(tmp.path(), "linkfault", "indi_robust_nmpc", kRunS, "  wbar: online\n");
  const fs::path xa = tmp.path() / "host-a.xml", xb = tmp.path() / "host-b.xml";
  EXPECT_EQ(make_profile(xa, std::string("--self ") + kAddrA + " --peer " + kAddrB), "");
  EXPECT_EQ(make_profile(xb, std::string("--self ") + kAddrB + " --peer " + kAddrA), "");
  const int domain = test_domain(slot);
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", xa.c_str(), 1);
  r.dir = tmp.path() / "dds";
  LinkEmulator em(net, linkem_args, tmp.path());
  EXPECT_TRUE(em.error().empty()) << em.error();
  if (!em.error().empty()) return r;
  std::string ip;
  run("command -v ip", &ip);
  while (!ip.empty() && ip.back() == '\n') ip.pop_back();
  {
    Child launch({ip,           "netns",
                  "exec",       net.a(),
                  "/bin/bash",  source_path("deploy/launch.sh"),
                  "--scenario", scenario.string(),
                  "--out",      r.dir.string(),
                  "--domain",   std::to_string(domain),
                  "--bin",      std::string(GUSTGUARD_BINARY_DIR) + "/bin",
                  "--clock",    "realtime",
                  "--qos-of",   "nmpc=" + xb.string(),
                  "--netns-of", "nmpc=" + net.b()},
                 tmp.path() / "launch.log");
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    bool started = false;
    while (r.rc < 0 && std::chrono::steady_clock::now() < end) {
      if (!started && read_file(r.dir / "logs" / "plant.log").find("start barrier passed") !=
                          std::string::npos) {
        started = true;
        if (during) during(em);
      }
      r.rc = launch.wait(0.02);
    }
  }
  EXPECT_EQ(em.stop(), 0) << em.log();
  r.stats = em.stats();
  r.summary = read_json(r.dir / "summary.json");
  r.launch_log = read_file(tmp.path() / "launch.log");
  remove_orphan_port_files(domain);
  return r;
}

std::uint64_t both(const nlohmann::json& s, const char* what) {
  return s["a_to_b"][what].get<std::uint64_t>() + s["b_to_a"][what].get<std::uint64_t>();
}

}  // namespace

TEST(LinkFaults, CutFor200msThenRestored) {
  GG_NETNS_PAIR_OR_SKIP(net, "x", prerequisites());
  TempDir tmp("linkfault-cut");
  static constexpr double kCutAtS = 1.0;  // [s] after the start barrier
  const LinkRun r = realtime_across_link(
      tmp, net, 3, {"--cut-for-s", "0.2", "--rt-priority", "90"}, [](LinkEmulator& em) {
        std::this_thread::sleep_for(std::chrono::duration<double>(kCutAtS));
        em.signal(SIGUSR1);
      });
  ASSERT_EQ(r.rc, 0) << r.launch_log;
  ASSERT_FALSE(r.summary.is_null());
  const auto& s = r.summary;
  const auto& d = s["distributed"];
  // Everything on a's side of the link was logged.
  EXPECT_EQ(d["missing_state_seqs"].get<long>(), 0);
  EXPECT_EQ(d["samples"]["state"].get<long>(), static_cast<long>(kRunS * 1000) + 1);
  EXPECT_EQ(d["samples"]["command"].get<long>(), static_cast<long>(kRunS * 100) + 1);
  // The cut happened once and the run saw it. Only a to b is sure to carry packets during it:
  // the worker in b publishes a plan in answer to a state, so once the states stop it sends
  // nothing until a heartbeat is due (a plan caught mid-solve is the only b-to-a packet a cut
  // can meet). That both directions are cut is fault.LinkEm.*'s to show.
  EXPECT_EQ(r.stats["cuts"].get<int>(), 1) << r.stats.dump(2);
  EXPECT_GE(r.stats["cut_s"].get<double>(), 0.2);
  EXPECT_EQ(r.stats["config"]["direction"].get<std::string>(), "both") << r.stats.dump(2);
  EXPECT_GT(r.stats["a_to_b"]["cut"].get<std::uint64_t>(), 0u) << r.stats.dump(2);
  const auto& indi = d["services"]["indi"]["status"];
  // 0.2 s without a plan at a 15 ms deadline: at least 10 whole periods missed.
  EXPECT_GE(indi["plan_deadline_misses"].get<long long>(), 10) << indi.dump(2);
  // Plans stop coming: indi shifts the last one and, past realtime.plan_max_age_ms (150 ms),
  // falls back; ticks after the cut drive indi from fresh plans again.
  const Csv tr = read_csv(r.dir / "trajectory.csv");
  const auto t = tr.column("t"), fb = tr.column("fallback"), age = tr.column("plan_age");
  double max_age_cut = 0, fallback_late = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] > kRunS - 1.0) fallback_late += fb[i];
    max_age_cut = std::max(max_age_cut, age[i]);
  }
  EXPECT_GE(max_age_cut, 15.0) << "no plan older than the cut's length (150 ms)";
  EXPECT_LT(s["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s.dump(2);
  std::printf(
      "[ link cut 0.2 s ] cut %.3f s; packets cut a_to_b %llu, b_to_a %llu; plan deadline "
      "misses %lld, fallback ticks %lld, oldest plan used %.0f ticks; fallback samples in the "
      "last second %.0f; peak pitch %.3f deg, LCO %.4f deg\n",
      r.stats["cut_s"].get<double>(),
      static_cast<unsigned long long>(r.stats["a_to_b"]["cut"].get<std::uint64_t>()),
      static_cast<unsigned long long>(r.stats["b_to_a"]["cut"].get<std::uint64_t>()),
      indi["plan_deadline_misses"].get<long long>(), indi["fallback_ticks"].get<long long>(),
      max_age_cut, fallback_late, s["peak_pitch_deg"].get<double>(),
      s["lco_pitch_amplitude_deg"].get<double>());
}

TEST(LinkFaults, FivePercentLossForAWholeRun) {
  GG_NETNS_PAIR_OR_SKIP(net, "y", prerequisites());
  TempDir tmp("linkfault-loss");
  const LinkRun r = realtime_across_link(
      tmp, net, 4, {"--loss-pct", "5", "--seed", "5", "--rt-priority", "90"}, nullptr);
  ASSERT_EQ(r.rc, 0) << r.launch_log;
  ASSERT_FALSE(r.summary.is_null());
  const auto& s = r.summary;
  const auto& d = s["distributed"];
  EXPECT_EQ(d["missing_state_seqs"].get<long>(), 0);
  const std::uint64_t packets = both(r.stats, "packets"), dropped = both(r.stats, "dropped");
  ASSERT_GT(packets, 1000u) << r.stats.dump(2);
  const double pct = 100.0 * dropped / packets, sigma = 100.0 * std::sqrt(0.05 * 0.95 / packets);
  EXPECT_NEAR(pct, 5.0, 5 * sigma) << r.stats.dump(2);
  // The logger's readers are reliable: every plan the worker wrote reached it, repaired.
  const auto& nmpc = d["services"]["nmpc"]["status"];
  EXPECT_EQ(d["samples"]["plan"].get<long long>(), nmpc["samples_out"].get<long long>())
      << d.dump(2);
  EXPECT_LT(s["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s.dump(2);
  const auto& indi = d["services"]["indi"]["status"];
  std::printf(
      "[ link loss 5 %% ] %llu of %llu packets dropped (%.2f %%); plans %lld published, %lld "
      "logged; plan deadline misses %lld, fallback ticks %lld; peak pitch %.3f deg, LCO %.4f "
      "deg\n",
      static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(packets), pct,
      nmpc["samples_out"].get<long long>(), d["samples"]["plan"].get<long long>(),
      indi["plan_deadline_misses"].get<long long>(), indi["fallback_ticks"].get<long long>(),
      s["peak_pitch_deg"].get<double>(), s["lco_pitch_amplitude_deg"].get<double>());
}
