// sensors.gust_preview and the preview_nmpc scheme: read, converted for the sensor, and bad values
// refused with the file, the key and what was expected.
#include <gtest/gtest.h>

#include <string>

#include "gustguard/scenario/scenario.hpp"
#include "scenario_files.hpp"

using gustguard::scenario::load_scenario;

namespace {

const std::string kBase =
    "duration_s: 1.0\n"
    "gust: {amplitude_mps: 4, frequency_hz: 2}\n"
    "controller:\n"
    "  scheme: preview_nmpc\n"
    "  wbar: 1200\n";

class PreviewValidation : public ScenarioFiles {};

TEST_F(PreviewValidation, SectionIsReadAndGivesTheSensor) {
  const auto s =
      load_scenario(write(
          kBase + "sensors:\n  gust_preview: {lead_ms: 40, noise_fraction: 0.05, bandwidth_hz: 30, "
                  "rate_hz: 250, seed: 9}\n"));
  const auto& g = s.sensors.gust_preview;
  EXPECT_TRUE(g.on);
  EXPECT_EQ(s.controller.nmpc.disturbance_law, "preview");
  EXPECT_DOUBLE_EQ(s.controller.nmpc.disturbance_decay_s, 0.02);
  EXPECT_DOUBLE_EQ(g.stale_ms, 5.0);
  const auto c = gustguard::scenario::gust_sensor_config(s);
  EXPECT_DOUBLE_EQ(c.lead_s, 0.04);
  EXPECT_DOUBLE_EQ(c.noise_std_mps, 0.2);  // 5 % of 4 m/s
  EXPECT_DOUBLE_EQ(c.bandwidth_hz, 30.0);
  EXPECT_EQ(c.period_samples, 4);
  EXPECT_EQ(c.seed, 9u);
  EXPECT_TRUE(s.uses_estimate());
  // The manifest's scenario carries the section as it was read.
  const auto j = gustguard::scenario::to_json(s);
  EXPECT_EQ(j["sensors"]["gust_preview"]["lead_ms"], 40.0);
  EXPECT_EQ(j["sensors"]["gust_preview"]["rate_hz"], 250.0);
  EXPECT_EQ(j["controller"]["preview_nmpc"]["law"], "preview");
}

TEST_F(PreviewValidation, DistanceGivesTheLeadAtTheAirspeed) {
  const auto s = load_scenario(write(kBase + "sensors:\n  gust_preview: {distance_m: 1.2}\n"));
  const auto c = gustguard::scenario::gust_sensor_config(s);
  EXPECT_DOUBLE_EQ(c.lead_s, 1.2 / s.params.U);
  EXPECT_EQ(c.noise_std_mps, 0.0);
  EXPECT_EQ(c.period_samples, 1);
}

TEST_F(PreviewValidation, BadSectionsNameTheirKey) {
  expect_refused(kBase, "sensors.gust_preview", "scheme preview_nmpc predicts with");
  expect_refused(kBase + "sensors:\n  gust_preview: {noise_fraction: 0.05}\n",
                 "sensors.gust_preview", "exactly one of lead_ms and distance_m");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 10, distance_m: 1}\n",
                 "sensors.gust_preview", "exactly one of lead_ms and distance_m");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 1001}\n",
                 "sensors.gust_preview.lead_ms", "expected");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 10, noise_fraction: -0.1}\n",
                 "sensors.gust_preview.noise_fraction", "expected");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 10, rate_hz: 300}\n",
                 "sensors.gust_preview.rate_hz", "a divisor of 1000");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 10, rate_hz: 100, stale_ms: 5}\n",
                 "sensors.gust_preview.stale_ms", "at least the report period");
  expect_refused(kBase + "sensors:\n  gust_preview: {lead_ms: 10, range_m: 3}\n",
                 "sensors.gust_preview.range_m", "unknown key");
  std::string other = kBase;
  other.replace(other.find("preview_nmpc"), 12, "indi_robust_nmpc");
  expect_refused(other + "sensors:\n  gust_preview: {lead_ms: 10}\n", "sensors.gust_preview",
                 "only scheme preview_nmpc uses a gust preview");
}

}  // namespace
