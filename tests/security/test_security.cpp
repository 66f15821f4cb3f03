// A rogue participant on the run's domain during a lockstep run (docs/security.md): with DDS
// Security (launch.sh --secure) the DDS layer keeps it out whatever it tries; without, the
// services' command authority and sample checks must. Either way the trajectory equals the
// in-process run's to the bit and the counters show the rejections.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "system_helpers.hpp"
#include "trajectory_check.hpp"

using namespace gg_system;

namespace {

constexpr double kDurationS = 2.0;  // [s] of the headline scheme: gust, tightening, recovery

// The certificates of the security tests (make-certs.sh --forged), in the build directory: made
// by the first test that needs them, checked by every one (flock: tests run in parallel). The
// directory is named after the script's contents, so that a change of its grants makes new ones.
const fs::path& certs() {
  static const fs::path dir =
      fs::path(GUSTGUARD_BINARY_DIR) /
      ("security-test-certs-" + std::to_string(std::hash<std::string>{}(read_file(
                                                   source_path("deploy/security/make-certs.sh"))) %
                                               1000000007ULL));
  static const bool ok = [] {
    const std::string mk = source_path("deploy/security/make-certs.sh");
    std::string out;
    const int rc = run("flock " + dir.string() + ".lock sh -c '" + mk + " --check " + dir.string() +
                           " 2>/dev/null || " + mk + " --force --forged " + dir.string() + "'",
                       &out);
    if (rc != 0) std::fprintf(stderr, "make-certs.sh failed (%d):\n%s\n", rc, out.c_str());
    return rc == 0;
  }();
  if (!ok) throw std::runtime_error("make-certs.sh failed");
  return dir;
}

bool services_built() {
  for (const char* exe :
       {"gustguard-indi", "gustguard-nmpc", "gustguard-bound", "gustguard-rogue", "gustguard-sim"})
    if (!have(exe)) return false;
  return true;
}

// Who the rogue is: no credentials at all, or a secure profile of make-certs.sh's identities.
enum class Rogue { kPlain, kValidNoPermission, kSelfSignedIdentity, kOverreachingGrant };
const char* identity(Rogue r) {
  switch (r) {
    case Rogue::kValidNoPermission:
      return "rogue";
    case Rogue::kSelfSignedIdentity:
      return "forged/selfsigned";
    case Rogue::kOverreachingGrant:
      return "forged/overreach";
    case Rogue::kPlain:
      break;
  }
  return "";
}

struct Result {
  fs::path dir;
  int launch_rc = -1;
  std::string launch_out;
  nlohmann::json summary, report;
  std::string logs;  // every service's log
};

// The clean run: gustguard-sim on the same scenario (the lockstep run equals it to the bit).
fs::path reference(const fs::path& scenario, const fs::path& out) {
  std::string log;
  const int rc = run(bin("gustguard-sim") + " --log-level warn --scenario " + scenario.string() +
                         " --out " + out.string(),
                     &log);
  if (rc != 0) throw std::runtime_error("gustguard-sim failed: " + log);
  return out / "trajectory.csv";
}

// A lockstep run (launch.sh, --secure when `secure`) with gustguard-rogue on its domain.
Result run_with_rogue(const fs::path& dir, const fs::path& scenario, int slot, bool secure,
                      Rogue who, const std::string& attacks) {
  Result r;
  r.dir = dir;
  const int domain = test_domain(slot);
  const std::string loopback = source_path("deploy/qos/loopback.xml");
  std::string profile = loopback;
  if (who != Rogue::kPlain) {
    profile = (dir / "rogue.xml").string();
    std::string out;
    const int rc = run(source_path("deploy/security/secure-profile.sh") + " " + certs().string() +
                           " " + identity(who) + " " + loopback + " > " + profile,
                       &out);
    if (rc != 0) throw std::runtime_error("secure-profile.sh failed: " + out);
  }
  std::vector<std::string> launch = {
      "/bin/bash",  source_path("deploy/launch.sh"),
      "--scenario", scenario.string(),
      "--out",      (dir / "run").string(),
      "--domain",   std::to_string(domain),
      "--bin",      (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string()};
  if (secure) launch.insert(launch.end(), {"--certs", certs().string()});
  Child run(launch, dir / "launch.log");
  // The rogue joins once launch.sh has taken the domain (it refuses one whose ports are bound:
  // services.txt has a line once the first service is started) and before the services are up
  // (they load the scenario and make their entities first).
  const fs::path started = dir / "run" / "services.txt";
  for (int i = 0;
       i < 1200 && !(fs::exists(started) && fs::file_size(started) > 0) && run.wait(0.0) < 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);
  const fs::path report = dir / "rogue.json";
  // Armed at its first state, or by a timer: a rogue the secure run lets read nothing sees no
  // state, and a lockstep run of 2 s may be over in 3.
  Child rogue({bin("gustguard-rogue"), "--domain", std::to_string(domain), "--attack", attacks,
               "--arm-after", secure ? "0.5" : "3", "--until-end", "--report", report.string()},
              dir / "rogue.log");
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", loopback.c_str(), 1);
  r.launch_rc = run.wait(240.0);
  r.launch_out = read_file(dir / "launch.log");
  rogue.signal(SIGTERM);
  EXPECT_EQ(rogue.wait(20.0), 0) << read_file(dir / "rogue.log");
  r.summary = read_json(dir / "run" / "summary.json");
  r.report = read_json(report);
  for (const char* s : {"plant", "indi", "nmpc", "bound", "logger"})
    r.logs += read_file(dir / "run" / "logs" / (std::string(s) + ".log"));
  remove_orphan_port_files(domain);
  return r;
}

// Under DDS Security: nothing the rogue wrote reached a service. Each of its writers was either
// refused by access control or never matched a reader.
void expect_no_writer_matched(const nlohmann::json& report) {
  ASSERT_TRUE(report.is_object()) << "no rogue report";
  EXPECT_TRUE(report["armed"].get<bool>()) << report.dump(2);
  int writers = 0;
  for (const char* group : {"writers", "raw_writers"}) {
    for (const auto& [topic, w] : report[group].items()) {
      ++writers;
      EXPECT_EQ(w["matched_max"].get<int>(), 0) << group << " " << topic << ": " << w.dump();
    }
  }
  EXPECT_GT(writers, 0) << report.dump(2);
}

long long service_counter(const nlohmann::json& summary, const char* svc, const char* field) {
  const auto& s = summary["distributed"]["services"][svc];
  return s.contains(field) ? s[field].get<long long>() : -1;
}

class Security : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!services_built()) GTEST_SKIP() << "services or gustguard-rogue not built";
    scenario_ =
        write_scenario(tmp_.path(), "security", "indi_robust_nmpc", kDurationS, "  wbar: online\n");
  }
  // The clean run's trajectory, made on first use (a case that skips needs none).
  const fs::path& ref() {
    if (ref_.empty()) ref_ = reference(scenario_, tmp_.path() / "sim");
    return ref_;
  }
  TempDir tmp_{"security"};
  fs::path scenario_, ref_;
};

}  // namespace

// --secure, a rogue with no credentials at all, every attack: it never matches a service (the
// DDS layer refuses it: participants without an identity are not admitted), the run is the clean
// one, and the services' participants counted the refusals.
TEST_F(Security, SecureRunKeepsOutARogueWithoutCredentials) {
  const Result r = run_with_rogue(tmp_.path(), scenario_, 20, true, Rogue::kPlain, "all");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  expect_no_writer_matched(r.report);
  EXPECT_EQ(r.report["states_seen"].get<long long>(), 0) << r.report.dump(2);
  EXPECT_EQ(r.report["commands_seen"].get<long long>(), 0);
  EXPECT_NE(r.logs.find("DDS Security refused participant"), std::string::npos)
      << "no service counted the refusal";
}

// --secure, a rogue with a valid identity whose grant allows no publication: access control
// refuses every writer it asks for (locally, and each service would refuse it remotely), so it
// can read the run but not act on it.
TEST_F(Security, SecureRunRefusesARogueWithoutPermissionToPublish) {
  const Result r =
      run_with_rogue(tmp_.path(), scenario_, 21, true, Rogue::kValidNoPermission, "all");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  expect_no_writer_matched(r.report);
  for (const char* group : {"writers", "raw_writers"}) {
    for (const auto& [topic, w] : r.report[group].items())
      EXPECT_FALSE(w["created"].get<bool>()) << topic << " writer was allowed: " << w.dump();
  }
  EXPECT_GT(r.report["states_seen"].get<long long>(), 0)
      << "its grant lets it read: it should have seen the run";
}

// --secure, forged credentials: indi's name on an identity from a CA of its own, carrying indi's
// real grant (so its command writer is allowed locally), and the rogue's real identity with a
// grant it signed itself (everything allowed locally). The services refuse the first at
// authentication (unknown identity CA) and the second at access control (the grant's signature
// does not verify against the run's permissions CA), and say so.
TEST_F(Security, SecureRunRefusesForgedCredentials) {
  for (const Rogue who : {Rogue::kSelfSignedIdentity, Rogue::kOverreachingGrant}) {
    SCOPED_TRACE(identity(who));
    TempDir dir("security-forged");
    const Result r =
        run_with_rogue(dir.path(), scenario_, 22, true, who, "command,status,plan,bound");
    ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
    expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
    expect_no_writer_matched(r.report);
    EXPECT_TRUE(r.report["writers"]["gustguard/command"]["created"].get<bool>())
        << "its own permissions allow the command writer: the test needs that";
    // Authentication: counted by the participant (dds::Participant::refused_participants);
    // access control: Fast DDS's own error.
    const char* said = who == Rogue::kSelfSignedIdentity ? "DDS Security refused participant"
                                                         : "Error validating remote permissions";
    EXPECT_NE(r.logs.find(said), std::string::npos) << "no service logged '" << said << "'";
  }
}

// Without DDS Security the services themselves refuse what is not this run's: launch.sh's run
// key proves who wrote each sample (docs/security.md, "The run key"), and every sample is checked
// against the run's ticks and envelope.

// Commands from another writer than indi's (one tick ahead, flap at -10 deg), plans and bounds
// from foreign writers.
TEST_F(Security, PlainRunIgnoresForeignCommandsPlansAndBounds) {
  const Result r =
      run_with_rogue(tmp_.path(), scenario_, 23, false, Rogue::kPlain, "command,plan,bound");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  ASSERT_GT(r.report["writers"]["gustguard/command"]["matched_max"].get<int>(), 0)
      << "the rogue's commands never reached the plant: the test tests nothing";
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  EXPECT_GT(service_counter(r.summary, "plant", "rejected"), 0) << r.summary.dump(2);
  EXPECT_GT(service_counter(r.summary, "indi", "rejected"), 0);
  EXPECT_GT(service_counter(r.summary, "nmpc", "rejected"), 0);
}

// indi's run-key claim, copied off discovery into the rogue's own USER_DATA, then commands one
// tick ahead of indi's: the claim names indi's GUID prefix, not the rogue's, so it proves nothing.
TEST_F(Security, PlainRunIgnoresACopiedClaim) {
  const Result r = run_with_rogue(tmp_.path(), scenario_, 31, false, Rogue::kPlain, "impersonate");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  ASSERT_TRUE(r.report["claim_copied"].get<bool>()) << r.report.dump(2);
  EXPECT_EQ(r.report["claim"].get<std::string>().rfind("gg-run-key-1 indi ", 0), 0u)
      << r.report.dump(2);
  ASSERT_GT(r.report["writers"]["gustguard/command"]["matched_max"].get<int>(), 0)
      << "the rogue's commands never reached the plant: the test tests nothing";
  ASSERT_GT(r.report["writers"]["gustguard/command"]["written"].get<long long>(), 0);
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  EXPECT_GT(service_counter(r.summary, "plant", "rejected"), 0) << r.summary.dump(2);
}

// A forged status/plant saying "failed" stops nobody.
TEST_F(Security, PlainRunIgnoresAForgedStatus) {
  const Result r = run_with_rogue(tmp_.path(), scenario_, 24, false, Rogue::kPlain, "status");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  ASSERT_GT(r.report["writers"]["gustguard/status/plant"]["written"].get<long long>(), 0);
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  for (const char* s : {"indi", "nmpc", "bound"})
    EXPECT_GT(service_counter(r.summary, s, "rejected"), 0) << s << ": " << r.summary.dump(2);
}

// Far-future ticks and seqs (9e13, 9e14, INT64_MAX) and states at alpha = 9.9 rad are rejected
// and counted, not adopted.
TEST_F(Security, PlainRunRejectsFarFutureTicksAndImplausibleStates) {
  const Result r = run_with_rogue(tmp_.path(), scenario_, 25, false, Rogue::kPlain, "future,alpha");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  for (const char* s : {"plant", "indi", "nmpc", "bound"})
    EXPECT_GT(service_counter(r.summary, s, "rejected"), 0) << s << ": " << r.summary.dump(2);
}

// Malformed payloads on every topic (a bool byte of 2, truncated, oversized): no service ends,
// nothing of them is used, and each service counted those on the topics it reads
// (ServiceHealth.undecodable_*, summary.json distributed.services.<svc>.undecodable; the
// logger's own in distributed.undecodable).
TEST_F(Security, PlainRunSurvivesMalformedPayloadsOnEveryTopic) {
  const Result r = run_with_rogue(tmp_.path(), scenario_, 26, false, Rogue::kPlain, "malformed");
  ASSERT_EQ(r.launch_rc, 0) << r.launch_out;
  for (const auto& [topic, w] : r.report["raw_writers"].items())
    EXPECT_GT(w["matched_max"].get<int>(), 0) << topic << " reached no reader";
  expect_same_trajectory(ref(), r.dir / "run" / "trajectory.csv");
  ASSERT_TRUE(r.summary.is_object()) << "no summary.json";
  // Sum of one service's per-topic counts; 0 when the summary has none.
  const auto total = [&](const std::string& pointer) {
    const nlohmann::json per_topic =
        r.summary.value(nlohmann::json::json_pointer(pointer), nlohmann::json());
    long long n = 0;
    if (per_topic.is_object())
      for (const auto& [topic, v] : per_topic.items()) n += v.get<long long>();
    return n;
  };
  for (const char* s : {"plant", "indi", "nmpc", "bound"})
    EXPECT_GT(total("/distributed/services/" + std::string(s) + "/undecodable"), 0)
        << s << ": " << r.summary.dump(2);
  EXPECT_GT(total("/distributed/undecodable"), 0) << "logger: " << r.summary.dump(2);
}

// The scenario's security.dds: true makes launch.sh run secure without --secure (certificates of
// the run's own, each service's profile its secure one), and a service started with a profile
// without DDS Security refuses to start (exit 2), naming the key and the profile file.
TEST_F(Security, ScenarioKeyMakesTheRunSecure) {
  const fs::path secure_scenario = tmp_.path() / "secure.yaml";
  std::ofstream(secure_scenario) << read_file(scenario_) << "security:\n  dds: true\n";
  const int domain = test_domain(28);
  std::string out;
  const int plain_rc = run(bin("gustguard-plant") + " --scenario " + secure_scenario.string() +
                               " --domain " + std::to_string(domain) + " --start-timeout 1",
                           &out);
  EXPECT_EQ(plain_rc, 2) << out;
  EXPECT_NE(out.find("security.dds"), std::string::npos) << out;
  EXPECT_NE(out.find("loopback.xml"), std::string::npos) << out;
  // launch.sh's checks before anything starts say the same.
  const int check_rc = run(
      bin("gustguard-plant") + " --scenario " + secure_scenario.string() + " --check-config", &out);
  EXPECT_EQ(check_rc, 2) << out;
  EXPECT_NE(out.find("security.dds"), std::string::npos) << out;

  const fs::path dir = tmp_.path() / "run";
  const int rc = run(source_path("deploy/launch.sh") + " --scenario " + secure_scenario.string() +
                         " --out " + dir.string() + " --domain " + std::to_string(domain) +
                         " --bin " + (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string(),
                     &out);
  ASSERT_EQ(rc, 0) << out;
  const auto manifest = read_json(dir / "manifest.json");
  for (const char* s : {"plant", "indi", "nmpc", "bound", "logger"}) {
    const std::string p = manifest["services"][s]["qos_profiles"].get<std::string>();
    EXPECT_EQ(p, (dir / "security" / "profiles" / (std::string(s) + ".xml")).string()) << s;
    EXPECT_NE(read_file(p).find("builtin.PKI-DH"), std::string::npos) << p;
  }
  expect_same_trajectory(ref(), dir / "trajectory.csv");
  remove_orphan_port_files(domain);
}

// --secure with the topics only some schemes use: the disturbance estimate (indi writes it, the
// worker reads it) and the worker's command reader of latency compensation. The grants allow them:
// the lockstep run equals the in-process one and the logger holds every sample; the realtime run
// compensates (the worker observed the delay from the command stream).
TEST_F(Security, SecureRunsCarryTheEstimateAndTheCompensatorsCommands) {
  const fs::path da = write_scenario(tmp_.path(), "secure-da", "disturbance_aware_nmpc", kDurationS,
                                     "  wbar: 1200\n  disturbance_aware_nmpc: {law: decay}\n");
  const fs::path comp = write_scenario(tmp_.path(), "secure-comp", "indi_robust_nmpc", kDurationS,
                                       "  wbar: online\nrealtime:\n  latency_compensation: true\n");
  const int domain = test_domain(28);
  const std::string bin_dir = (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string();
  std::string out;
  const fs::path d1 = tmp_.path() / "run-da";
  int rc = run(source_path("deploy/launch.sh") + " --scenario " + da.string() + " --out " +
                   d1.string() + " --domain " + std::to_string(domain) + " --bin " + bin_dir +
                   " --secure --certs " + certs().string(),
               &out);
  ASSERT_EQ(rc, 0) << out;
  expect_same_trajectory(reference(da, tmp_.path() / "sim-da"), d1 / "trajectory.csv");
  const auto dist = read_json(d1 / "summary.json")["distributed"];
  const long long ticks = dist["expected_ticks"].get<long long>();
  for (const char* t : {"plan", "command", "residue", "bound"})
    EXPECT_EQ(dist["samples"][t].get<long long>(), ticks) << t << ": " << dist.dump(2);

  const fs::path d2 = tmp_.path() / "run-comp";
  rc = run(source_path("deploy/launch.sh") + " --scenario " + comp.string() + " --out " +
               d2.string() + " --domain " + std::to_string(domain) + " --bin " + bin_dir +
               " --clock realtime --secure --certs " + certs().string(),
           &out);
  ASSERT_EQ(rc, 0) << out;
  const std::string nmpc = read_file(d2 / "logs" / "nmpc.log");
  EXPECT_NE(nmpc.find("latency compensation: plans now solved"), std::string::npos) << nmpc;
  remove_orphan_port_files(domain);
}

// --certs that are not a directory, or whose material does not check, are refused (exit 2,
// naming the option) before any service starts.
TEST_F(Security, LaunchRefusesCertsThatDoNotCheck) {
  const fs::path empty = tmp_.path() / "empty-certs";
  fs::create_directories(empty);
  for (const fs::path& c : {tmp_.path() / "no-such-certs", empty}) {
    std::string out;
    const int rc = run(source_path("deploy/launch.sh") + " --scenario " + scenario_.string() +
                           " --out " + (tmp_.path() / "run").string() + " --certs " + c.string() +
                           " --bin " + (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string(),
                       &out);
    EXPECT_EQ(rc, 2) << out;
    EXPECT_NE(out.find("--certs " + c.string()), std::string::npos) << out;
    EXPECT_EQ(out.find("on domain"), std::string::npos) << "a run was started:\n" << out;
  }
}

// --secure, preview_nmpc: the gust reports are the gust sensor's alone. Started with another
// service's identity (nmpc's, whose grant publishes plans) or the rogue's (none), gustguard-
// gustsensor is refused its gust_report writer by access control and exits; with its own, the
// secure lockstep run equals the in-process one to the bit, the preview in every solve.
TEST_F(Security, OnlyTheGustSensorMayPublishGustReports) {
  if (!have("gustguard-gustsensor")) GTEST_SKIP() << "gustguard-gustsensor is not built yet";
  const fs::path scenario = write_scenario(
      tmp_.path(), "preview", "preview_nmpc", kDurationS,
      "  wbar: 1200\n  preview_nmpc: {decay_s: 0.02, smooth_ms: 20, deadband_mps: 0.15}\n"
      "sensors:\n  gust_preview: {lead_ms: 100, noise_fraction: 0.05, bandwidth_hz: 50, seed: "
      "1}\n");
  const int domain = test_domain(14);
  const std::string loopback = source_path("deploy/qos/loopback.xml");
  for (const char* who : {"nmpc", "rogue"}) {
    const fs::path profile = tmp_.path() / (std::string(who) + ".xml");
    std::string out;
    ASSERT_EQ(run(source_path("deploy/security/secure-profile.sh") + " " + certs().string() + " " +
                      who + " " + loopback + " > " + profile.string(),
                  &out),
              0)
        << out;
    const fs::path log = tmp_.path() / (std::string("gustsensor-as-") + who + ".log");
    Child sensor({"/usr/bin/env", "FASTRTPS_DEFAULT_PROFILES_FILE=" + profile.string(),
                  bin("gustguard-gustsensor"), "--scenario", scenario.string(), "--domain",
                  std::to_string(domain)},
                 log);
    const int rc = sensor.wait(20.0);
    EXPECT_NE(rc, 0) << who << ": gustguard-gustsensor ran with another identity's grant";
    EXPECT_NE(rc, -1) << who << ": still running: its gust_report writer was allowed";
    EXPECT_NE(read_file(log).find("cannot create writer on gustguard/gust_report"),
              std::string::npos)
        << who << ":\n"
        << read_file(log);
  }
  std::string out;
  const fs::path sim = reference(scenario, tmp_.path() / "sim-preview");
  const int rc =
      run(source_path("deploy/launch.sh") + " --scenario " + scenario.string() + " --out " +
              (tmp_.path() / "run-preview").string() + " --domain " + std::to_string(domain) +
              " --bin " + (fs::path(GUSTGUARD_BINARY_DIR) / "bin").string() + " --certs " +
              certs().string(),
          &out);
  ASSERT_EQ(rc, 0) << out;
  expect_same_trajectory(sim, tmp_.path() / "run-preview" / "trajectory.csv");
  const auto summary = read_json(tmp_.path() / "run-preview" / "summary.json");
  EXPECT_EQ(summary["preview"]["fallback_solves"], 0) << summary["preview"].dump();
  EXPECT_GT(summary["preview"]["solves"].get<long>(), 0);
  remove_orphan_port_files(domain);
}
