// Realtime on loopback: a 5 s run completes, the LCO is gone, and the deadline and fallback
// counters are reported (their values are benchmark figures, not assertions). RUN_SERIAL.
#include <cmath>

#include <gtest/gtest.h>

#include "system_helpers.hpp"

using namespace gg_system;

TEST(Realtime, FiveSecondRunRemovesLcoAndReportsCounters) {
  for (const char* exe : {"gustguard-indi", "gustguard-nmpc", "gustguard-bound"}) {
    if (!have(exe)) GTEST_SKIP() << exe << " is not built yet";
  }
  TempDir tmp("realtime");
  const fs::path scenario =
      write_scenario(tmp.path(), "realtime", "indi_robust_nmpc", 5.0, "  wbar: online\n");
  std::string out;
  const int rc = run(source_path("deploy/launch.sh") + " --clock realtime --scenario " +
                         scenario.string() + " --out " + (tmp.path() / "dds").string() + " --domain " +
                         std::to_string(test_domain(10)) + " --bin " + GUSTGUARD_BINARY_DIR + "/bin",
                     &out);
  ASSERT_EQ(rc, 0) << out;
  const auto s = read_json(tmp.path() / "dds" / "summary.json");
  ASSERT_FALSE(s.is_null());
  // Open loop, this gust leaves an LCO of about 4.8 deg; closed loop it decays away.
  EXPECT_LT(s["lco_pitch_amplitude_deg"].get<double>(), 0.5) << s.dump(2);
  const auto& svc = s["distributed"]["services"];
  for (const char* name : {"plant", "indi", "nmpc", "bound"}) {
    ASSERT_TRUE(svc.contains(name)) << name;
    EXPECT_TRUE(svc[name].contains("deadline_misses")) << name;
    EXPECT_TRUE(svc[name].contains("fallbacks")) << name;
  }
  EXPECT_EQ(s["distributed"]["samples"]["state"].get<long>(), 5001);
  std::printf("realtime 5 s: LCO %.4f deg; indi deadline misses %lld, fallbacks %lld; plant "
              "deadline misses %lld, fallbacks %lld; indi hop (state->command) p99 %.3f ms\n",
              s["lco_pitch_amplitude_deg"].get<double>(),
              svc["indi"]["deadline_misses"].get<long long>(), svc["indi"]["fallbacks"].get<long long>(),
              svc["plant"]["deadline_misses"].get<long long>(), svc["plant"]["fallbacks"].get<long long>(),
              s["latency_ms"]["state_to_command"]["p99"].get<double>());
}
