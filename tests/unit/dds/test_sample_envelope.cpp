// The run's physical envelope and the checks that hold every sample to it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gustguard/dds/admission/envelope.hpp"
#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "scenarios.hpp"

namespace msg = gustguard::msg;
namespace ggdds = gustguard::dds;
namespace model = gustguard::model;
namespace scenario = gustguard::scenario;

namespace {
const scenario::Scenario& headline() {
  static const scenario::Scenario s = gustguard::test::headline_scenario();
  return s;
}
const ggdds::Envelope& env() {
  static const ggdds::Envelope e = ggdds::envelope_of(headline());
  return e;
}
msg::State state(long seq, double alpha) {
  msg::State m;
  ggdds::stamp(m.hdr(), seq, seq / 10, static_cast<double>(seq) * 0.001);
  m.x()[model::kAlpha] = alpha;
  return m;
}
msg::Plan plan(long seq) {
  msg::Plan m;
  ggdds::stamp(m.hdr(), seq, seq / 10, static_cast<double>(seq) * 0.001);
  m.horizon(static_cast<uint16_t>(env().horizon));
  m.step_s(env().step_s);
  m.status(0);  // success: every number is checked
  for (int i = 0; i < env().horizon; ++i) {
    m.alpha_lo()[i] = -0.3;
    m.alpha_hi()[i] = 0.3;
  }
  return m;
}
}  // namespace

// The headline scenario (paper set, G = 4 m/s): the wing's own worst cases reach 0.44 rad of
// pitch (open loop 0.42); the envelope admits them with the margin, and nothing near 10 rad.
TEST(Envelope, HeadlineScenarioIsTightAroundTheWingsWorstCase) {
  const ggdds::Envelope& e = env();
  EXPECT_FALSE(e.diverged) << e.why;
  EXPECT_GT(e.truth[model::kAlpha], 0.44);
  EXPECT_LT(e.truth[model::kAlpha], 1.0);
  EXPECT_GT(e.truth[model::kH], 0.024);
  EXPECT_LT(e.truth[model::kH], 0.1);
  EXPECT_LT(e.truth[model::kAlphadot], 10.0);
  EXPECT_NEAR(e.truth[model::kBeta], 1.01 * headline().params.beta_max, 1e-12);
  EXPECT_EQ(e.measured, e.truth) << "no sensor noise in the headline scenario";
  // The in-process run's largest residue (1816 rad/s^2, trajectory.csv) is inside.
  EXPECT_GT(e.residue[1], 1816.0);
  EXPECT_LT(e.residue[1], 2.0e4);
  EXPECT_GE(e.wbar_max, e.residue[1]);
  EXPECT_EQ(e.horizon, headline().controller.nmpc.horizon_steps);
  std::printf(
      "[ envelope ] |h| %.4g m, |alpha| %.4g rad, |hdot| %.4g m/s, |alphadot| %.4g rad/s, "
      "|beta| %.4g rad; |w| %.4g m/s^2, %.4g rad/s^2; |w_res| %.4g, %.4g; |beta_d| %.4g rad; "
      "wbar <= %.4g; x*: %.4g, %.4g, %.4g, %.4g, %.4g\n",
      e.truth[0], e.truth[1], e.truth[2], e.truth[3], e.truth[4], e.disturbance[0],
      e.disturbance[1], e.residue[0], e.residue[1], e.beta_d_max, e.wbar_max, e.prediction[0],
      e.prediction[1], e.prediction[2], e.prediction[3], e.prediction[4]);
}

TEST(Envelope, SensorNoiseWidensTheMeasuredEnvelope) {
  scenario::Scenario s = headline();
  s.sensors.noise_std = {1e-4, 1e-3, 1e-3, 1e-2, 1e-3};
  const ggdds::Envelope e = ggdds::envelope_of(s);
  for (int i = 0; i < model::kNx; ++i) {
    EXPECT_NEAR(e.measured[i], e.truth[i] + ggdds::kNoiseSigmas * s.sensors.noise_std[i], 1e-12);
  }
  EXPECT_GT(e.disturbance[1], env().disturbance[1]);
}

// A gust the model cannot integrate (50 m/s against U = 15 m/s): the worst case diverges, the
// envelope falls back to the loose limits and says why.
TEST(Envelope, DivergingWorstCaseFallsBackToTheLooseLimits) {
  scenario::Scenario s = headline();
  s.gust.amplitude_mps = 50.0;
  const ggdds::Envelope e = ggdds::envelope_of(s);
  EXPECT_TRUE(e.diverged);
  EXPECT_NE(e.why.find("does not stay finite"), std::string::npos);
  EXPECT_EQ(e.truth[model::kAlpha], 10.0);
}

// What was rejected before stays rejected: NaN, Inf, 1e300, another IDL version, a negative
// seq, a bad horizon, an unknown status.
TEST(Validation, CorruptSamplesAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ggdds::check(state(100, 0.1), env()), "");
  for (double bad : {nan, inf, -inf, 1e300}) {
    EXPECT_NE(ggdds::check(state(100, bad), env()), "") << bad;
  }
  msg::State v = state(100, 0.1);
  v.hdr().version(static_cast<uint16_t>(msg::kIdlVersion + 1));
  EXPECT_NE(ggdds::check(v, env()).find("IDL version"), std::string::npos);
  msg::State neg = state(100, 0.1);
  neg.hdr().seq(-1);
  EXPECT_NE(ggdds::check(neg, env()).find("seq -1 < 0"), std::string::npos);

  EXPECT_EQ(ggdds::check(plan(100), env()), "");
  for (int h : {0, env().horizon - 1, env().horizon + 1, 33, 65535}) {
    msg::Plan p = plan(100);
    p.horizon(static_cast<uint16_t>(h));
    EXPECT_NE(ggdds::check(p, env()).find("horizon"), std::string::npos) << h;
  }
  msg::Plan st = plan(100);
  st.status(7);
  EXPECT_NE(ggdds::check(st, env()).find("status 7 unknown"), std::string::npos);
}

// The case: a state at alpha = 9.9 rad passed the +-10 rad limits and drove INDI's
// residues to 5.7e8. Now the state, and any residue or bound of that size, is rejected.
TEST(Validation, StatesTheWingCannotBeInAreRejected) {
  EXPECT_NE(ggdds::check(state(100, 9.9), env()).find("x.alpha = 9.9 outside"), std::string::npos);
  EXPECT_NE(ggdds::check(state(100, 1.0), env()), "");
  EXPECT_EQ(ggdds::check(state(100, 0.44), env()), "");
  msg::Residue r;
  ggdds::stamp(r.hdr(), 100, 10, 0.1);
  r.valid(true);
  r.w_alpha(1800.0);
  r.w_res_alpha(1800.0);
  EXPECT_EQ(ggdds::check(r, env()), "");
  r.w_res_alpha(5.7e8);
  EXPECT_NE(ggdds::check(r, env()).find("w_res_alpha"), std::string::npos);
  r.valid(false);
  EXPECT_EQ(ggdds::check(r, env()), "") << "an unsettled estimate's numbers are not used";
  msg::Bound b;
  ggdds::stamp(b.hdr(), 100, 10, 0.1);
  b.wbar(1.0e7);
  EXPECT_NE(ggdds::check(b, env()).find("wbar"), std::string::npos);
  b.wbar(-1.0);
  EXPECT_NE(ggdds::check(b, env()).find("wbar"), std::string::npos);
  b.wbar(100.0);
  EXPECT_EQ(ggdds::check(b, env()), "");
  b.window_fill(static_cast<int32_t>(env().window_fill_max + 1));
  EXPECT_NE(ggdds::check(b, env()).find("window_fill"), std::string::npos);
}

TEST(Validation, CommandsAndTruthStayInsideTheActuatorAndTheGust) {
  const double bm = headline().params.beta_max;
  msg::Command c;
  ggdds::stamp(c.hdr(), 100, 10, 0.1);
  c.beta_c(bm);
  c.u0(-bm);
  c.beta_d(60.0);  // INDI's desired deflection is not limited (the headline run reaches 70 rad)
  EXPECT_EQ(ggdds::check(c, env()), "");
  c.beta_c(bm * 1.001);
  EXPECT_NE(ggdds::check(c, env()).find("beta_c"), std::string::npos);
  msg::Truth t;
  ggdds::stamp(t.hdr(), 100, 10, 0.1);
  t.gust_mps(4.0);
  EXPECT_EQ(ggdds::check(t, env()), "");
  t.gust_mps(4.5);
  EXPECT_NE(ggdds::check(t, env()).find("gust_mps"), std::string::npos);
  t.gust_mps(0.0);
  t.command_source(4);
  EXPECT_NE(ggdds::check(t, env()).find("command_source"), std::string::npos);
}

TEST(Validation, HeaderTimeIsTheSamplesSeq) {
  msg::State m = state(100, 0.0);
  m.hdr().sim_time_s(0.2);
  EXPECT_NE(ggdds::check(m, env()).find("sim_time_s"), std::string::npos);
  m.hdr().sim_time_s(0.1 + 1e-9);
  EXPECT_EQ(ggdds::check(m, env()), "");
}

TEST(Validation, StatusWithAnUnknownStateIsRejected) {
  msg::ServiceHealth h;
  h.version(msg::kIdlVersion);
  EXPECT_EQ(ggdds::check(h), "");
  h.service_state(5);
  EXPECT_NE(ggdds::check(h).find("service_state 5 unknown"), std::string::npos);
  h.service_state(4);
  h.clock(2);
  EXPECT_NE(ggdds::check(h).find("clock"), std::string::npos);
  h.clock(1);
  h.version(1);
  EXPECT_NE(ggdds::check(h).find("IDL version"), std::string::npos);
}

// A gust sensor's report: only in a run with sensors.gust_preview, with this run's lead, stamped
// at its sample, and no further from still air than the gust and its noise reach.
TEST(Validation, GustReportsAreThoseOfThisRunsSensor) {
  msg::GustReport none;
  ggdds::stamp(none.hdr(), 0, -1, 0.0);
  EXPECT_NE(ggdds::check(none, env()).find("sensors.gust_preview"), std::string::npos);
  static const scenario::Scenario s = gustguard::test::shipped_scenario("preview_nmpc_g4.yaml");
  const ggdds::Envelope e = ggdds::envelope_of(s);
  ASSERT_TRUE(e.preview);
  EXPECT_EQ(e.preview_first_sample, -100);  // 100 ms ahead: the first step reports from -0.1 s
  msg::GustReport m;
  ggdds::stamp(m.hdr(), 0, -1, 0.0);
  m.sample(-100);
  m.t_s(-0.1);
  m.lead_s(0.1);
  m.gust_mps(4.5);  // 4 m/s and 5 % noise
  EXPECT_EQ(ggdds::check(m, e), "");
  m.sample(1);  // after the sample the sensor had stepped to
  EXPECT_NE(ggdds::check(m, e).find("sample"), std::string::npos);
  m.sample(-101);
  EXPECT_NE(ggdds::check(m, e).find("sample"), std::string::npos);
  m.sample(-100);
  m.t_s(-0.2);
  EXPECT_NE(ggdds::check(m, e).find("t_s"), std::string::npos);
  m.t_s(-0.1);
  m.lead_s(0.05);
  EXPECT_NE(ggdds::check(m, e).find("lead_s"), std::string::npos);
  m.lead_s(0.1);
  m.gust_mps(8.0);
  EXPECT_NE(ggdds::check(m, e).find("gust_mps"), std::string::npos);
  m.gust_mps(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(ggdds::check(m, e).find("gust_mps"), std::string::npos);
  // A plan's preview: a headline (no sensor) plan carries none.
  msg::Plan p = plan(100);
  p.preview_steps(-1);
  EXPECT_EQ(ggdds::check(p, env()), "");
  p.preview_steps(3);
  EXPECT_NE(ggdds::check(p, env()).find("preview_steps"), std::string::npos);
}
