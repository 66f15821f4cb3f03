// The conversions between topic types and library types carry every field they handle both ways.
#include <gtest/gtest.h>

#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/run/node.hpp"

namespace msg = gustguard::msg;
namespace ggdds = gustguard::dds;
namespace nmpc = gustguard::nmpc;
namespace scheme = gustguard::scheme;
namespace model = gustguard::model;

TEST(Convert, StateRoundTrips) {
  model::State x;
  x << 0.01, -0.02, 0.3, -0.4, 0.05;
  msg::State m;
  ggdds::from_state(x, &m);
  EXPECT_EQ(ggdds::to_state(m), x);
}

TEST(Convert, PlanRoundTrips) {
  nmpc::Plan p;
  p.seq = 120;
  p.tick = 12;
  p.t = 0.12;
  p.horizon = 20;
  p.step_s = 0.025;
  p.wbar = 3.5;
  p.w_h = -0.75;
  p.w_alpha = 812.5;
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) {
    p.u[i] = 0.001 * i;
    p.alpha_lo[i] = -0.1 - 0.001 * i;
    p.alpha_hi[i] = 0.1 + 0.001 * i;
    p.slack[i] = 1e-4 * i;
  }
  for (int i = 0; i <= nmpc::kMaxHorizon; ++i) {
    for (int j = 0; j < model::kNx; ++j) p.x[i][j] = 0.01 * i + 0.001 * j;
  }
  p.status = nmpc::SolveStatus::kAcceptable;
  p.iterations = 17;
  p.solve_ms = 4.5;
  p.cost = 12.25;
  msg::Plan m;
  ggdds::stamp(m.hdr(), p.seq, p.tick, p.t);
  ggdds::from_plan(p, &m);
  const nmpc::Plan q = ggdds::to_plan(m);
  EXPECT_EQ(q.seq, p.seq);
  EXPECT_EQ(q.tick, p.tick);
  EXPECT_EQ(q.t, p.t);
  EXPECT_EQ(q.horizon, p.horizon);
  EXPECT_EQ(q.step_s, p.step_s);
  EXPECT_EQ(q.wbar, p.wbar);
  EXPECT_EQ(q.w_h, p.w_h);
  EXPECT_EQ(q.w_alpha, p.w_alpha);
  EXPECT_EQ(q.u, p.u);
  EXPECT_EQ(q.alpha_lo, p.alpha_lo);
  EXPECT_EQ(q.alpha_hi, p.alpha_hi);
  EXPECT_EQ(q.slack, p.slack);
  for (int i = 0; i <= nmpc::kMaxHorizon; ++i) EXPECT_EQ(q.x[i], p.x[i]) << i;
  EXPECT_EQ(q.status, p.status);
  EXPECT_EQ(q.iterations, p.iterations);
  EXPECT_EQ(q.solve_ms, p.solve_ms);
  EXPECT_EQ(q.cost, p.cost);
}

TEST(Convert, CommandResidueBoundRoundTrip) {
  scheme::CommandSample c;
  c.seq = 50;
  c.tick = 5;
  c.beta_c = 0.01;
  c.u0 = 0.02;
  c.beta_ref = 0.03;
  c.beta_d = 0.04;
  c.beta_f = 0.05;
  c.plan_age = 3;
  c.saturated = true;
  c.fallback = false;
  c.nonfinite = true;
  msg::Command mc;
  ggdds::stamp(mc.hdr(), c.seq, c.tick, 0.05);
  ggdds::from_command(c, &mc);
  const scheme::CommandSample c2 = ggdds::to_command(mc);
  EXPECT_EQ(c2.seq, c.seq);
  EXPECT_EQ(c2.tick, c.tick);
  EXPECT_EQ(c2.beta_c, c.beta_c);
  EXPECT_EQ(c2.u0, c.u0);
  EXPECT_EQ(c2.beta_ref, c.beta_ref);
  EXPECT_EQ(c2.beta_d, c.beta_d);
  EXPECT_EQ(c2.beta_f, c.beta_f);
  EXPECT_EQ(c2.plan_age, c.plan_age);
  EXPECT_EQ(c2.saturated, c.saturated);
  EXPECT_EQ(c2.fallback, c.fallback);
  EXPECT_EQ(c2.nonfinite, c.nonfinite);

  scheme::ResidueSample r;
  r.seq = 60;
  r.tick = 6;
  r.w_h = 1.5;
  r.w_alpha = -2.5;
  r.w_res_h = 0.5;
  r.w_res_alpha = -0.25;
  r.valid = true;
  msg::Residue mr;
  ggdds::stamp(mr.hdr(), r.seq, r.tick, 0.06);
  ggdds::from_residue(r, &mr);
  const scheme::ResidueSample r2 = ggdds::to_residue(mr);
  EXPECT_EQ(r2.seq, r.seq);
  EXPECT_EQ(r2.tick, r.tick);
  EXPECT_EQ(r2.w_h, r.w_h);
  EXPECT_EQ(r2.w_alpha, r.w_alpha);
  EXPECT_EQ(r2.w_res_h, r.w_res_h);
  EXPECT_EQ(r2.w_res_alpha, r.w_res_alpha);
  EXPECT_EQ(r2.valid, r.valid);

  scheme::BoundSample b;
  b.seq = 70;
  b.tick = 7;
  b.wbar = 9.75;
  b.window_fill = 42;
  msg::Bound mb;
  ggdds::stamp(mb.hdr(), b.seq, b.tick, 0.07);
  ggdds::from_bound(b, &mb);
  const scheme::BoundSample b2 = ggdds::to_bound(mb);
  EXPECT_EQ(b2.seq, b.seq);
  EXPECT_EQ(b2.tick, b.tick);
  EXPECT_EQ(b2.wbar, b.wbar);
  EXPECT_EQ(b2.window_fill, b.window_fill);
}

TEST(Convert, EstimateRoundTrips) {
  scheme::EstimateSample e;
  e.seq = 80;
  e.tick = 8;
  e.w_h = -0.125;
  e.w_alpha = 1753.25;
  e.valid = true;
  msg::Estimate m;
  ggdds::stamp(m.hdr(), e.seq, e.tick, 0.08);
  ggdds::from_estimate(e, &m);
  const scheme::EstimateSample e2 = ggdds::to_estimate(m);
  EXPECT_EQ(e2.seq, e.seq);
  EXPECT_EQ(e2.tick, e.tick);
  EXPECT_EQ(e2.w_h, e.w_h);
  EXPECT_EQ(e2.w_alpha, e.w_alpha);
  EXPECT_EQ(e2.valid, e.valid);
}

TEST(Convert, PlanPreviewAndGustReportRoundTrip) {
  nmpc::Plan p;
  p.preview_steps = 20;
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) p.preview_gust[i] = 0.125 * i;
  msg::Plan m;
  ggdds::from_plan(p, &m);
  const nmpc::Plan q = ggdds::to_plan(m);
  EXPECT_EQ(q.preview_steps, 20);
  EXPECT_EQ(q.preview_gust, p.preview_gust);
  p.preview_steps = -1;
  ggdds::from_plan(p, &m);
  EXPECT_EQ(ggdds::to_plan(m).preview_steps, -1);

  const model::GustMeasurement g{-37, -0.037, 0.1, 3.25};
  msg::GustReport r;
  ggdds::from_gust_report(g, &r);
  const model::GustMeasurement h = ggdds::to_gust_report(r);
  EXPECT_EQ(h.seq, g.seq);
  EXPECT_EQ(h.t_s, g.t_s);
  EXPECT_EQ(h.lead_s, g.lead_s);
  EXPECT_EQ(h.gust_mps, g.gust_mps);
}
