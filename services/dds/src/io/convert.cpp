#include "gustguard/dds/io/convert.hpp"

#include <cmath>

#include "gustguard/dds/io/fields.hpp"

namespace gustguard::dds {

// The members each conversion below (and each check in validation.cpp) handles, against the IDL
// (fields.hpp): a member added to a type, or removed, fails the build here until the code below
// handles it.
static_assert(fields::members_are<msg::Header>({"version", "seq", "tick", "sim_time_s",
                                                "publish_ns", "flags"}),
              "msg::Header changed in the IDL: update check(Header) and the to_* conversions");
static_assert(fields::members_are<msg::State>({"hdr", "x"}),
              "msg::State changed in the IDL: update check(State), to_state, from_state");
static_assert(fields::members_are<msg::Truth>({"hdr", "x", "gust_mps", "beta_c", "command_age_ms",
                                               "command_source"}),
              "msg::Truth changed in the IDL: update check(Truth)");
static_assert(fields::members_are<msg::Plan>({"hdr", "horizon", "step_s", "wbar", "w_h", "w_alpha",
                                              "u", "x", "alpha_lo", "alpha_hi", "slack", "status",
                                              "iterations", "solve_ms", "cost", "source",
                                              "preview_steps", "preview_gust"}),
              "msg::Plan changed in the IDL: update check(Plan), to_plan, from_plan");
static_assert(fields::members_are<msg::Command>({"hdr", "beta_c", "u0", "beta_ref", "beta_d",
                                                 "beta_f", "plan_age", "plan_tick", "plan_step",
                                                 "plan_source", "plan_publish_ns", "saturated",
                                                 "fallback", "nonfinite"}),
              "msg::Command changed in the IDL: update check(Command), to_command, from_command");
static_assert(fields::members_are<msg::Residue>({"hdr", "w_h", "w_alpha", "w_res_h", "w_res_alpha",
                                                 "valid"}),
              "msg::Residue changed in the IDL: update check(Residue), to_residue, from_residue");
static_assert(fields::members_are<msg::Estimate>({"hdr", "w_h", "w_alpha", "valid"}),
              "msg::Estimate changed in the IDL: update check(Estimate), to_estimate, "
              "from_estimate");
static_assert(fields::members_are<msg::GustReport>({"hdr", "sample", "t_s", "lead_s", "gust_mps"}),
              "msg::GustReport changed in the IDL: update check(GustReport), to_gust_report, "
              "from_gust_report");
static_assert(fields::members_are<msg::Bound>({"hdr", "wbar", "window_fill"}),
              "msg::Bound changed in the IDL: update check(Bound), to_bound, from_bound");
// The arrays hold what the library types hold.
static_assert(fields::extent<decltype(msg::State().x())> == model::kNx);
static_assert(fields::extent<decltype(msg::Truth().x())> == model::kNx);
static_assert(fields::extent<decltype(msg::Plan().u())> == nmpc::kMaxHorizon);
static_assert(fields::extent<decltype(msg::Plan().alpha_lo())> == nmpc::kMaxHorizon);
static_assert(fields::extent<decltype(msg::Plan().alpha_hi())> == nmpc::kMaxHorizon);
static_assert(fields::extent<decltype(msg::Plan().slack())> == nmpc::kMaxHorizon);
static_assert(fields::extent<decltype(msg::Plan().preview_gust())> == nmpc::kMaxHorizon);
static_assert(fields::extent<decltype(msg::Plan().x())> ==
              std::tuple_size_v<decltype(nmpc::Plan::x)>);
static_assert(fields::extent<decltype(msg::Plan().x()[0])> == model::kNx);
static_assert(msg::kMaxHorizon == nmpc::kMaxHorizon && msg::kNx == model::kNx);

model::State to_state(const msg::State& m) {
  model::State x;
  for (int i = 0; i < model::kNx; ++i) x[i] = m.x()[i];
  return x;
}

void from_state(const model::State& x, msg::State* m) {
  for (int i = 0; i < model::kNx; ++i) m->x()[i] = x[i];
}

nmpc::Plan to_plan(const msg::Plan& m) {
  nmpc::Plan p;
  p.seq = m.hdr().seq();
  p.tick = m.hdr().tick();
  p.t = m.hdr().sim_time_s();
  p.horizon = m.horizon();
  p.step_s = m.step_s();
  p.wbar = m.wbar();
  p.w_h = m.w_h();
  p.w_alpha = m.w_alpha();
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) {
    p.u[i] = m.u()[i];
    p.alpha_lo[i] = m.alpha_lo()[i];
    p.alpha_hi[i] = m.alpha_hi()[i];
    p.slack[i] = m.slack()[i];
  }
  for (int i = 0; i <= nmpc::kMaxHorizon; ++i) {
    for (int j = 0; j < model::kNx; ++j) p.x[i][j] = m.x()[i][j];
  }
  p.status = static_cast<nmpc::SolveStatus>(m.status());
  p.iterations = m.iterations();
  p.solve_ms = m.solve_ms();
  p.cost = m.cost();
  p.source = m.source();
  p.preview_steps = m.preview_steps();
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) p.preview_gust[i] = m.preview_gust()[i];
  return p;
}

void from_plan(const nmpc::Plan& p, msg::Plan* m) {
  m->horizon(static_cast<uint16_t>(p.horizon));
  m->step_s(p.step_s);
  m->wbar(p.wbar);
  m->w_h(p.w_h);
  m->w_alpha(p.w_alpha);
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) {
    m->u()[i] = p.u[i];
    m->alpha_lo()[i] = p.alpha_lo[i];
    m->alpha_hi()[i] = p.alpha_hi[i];
    m->slack()[i] = p.slack[i];
  }
  for (int i = 0; i <= nmpc::kMaxHorizon; ++i) {
    for (int j = 0; j < model::kNx; ++j) m->x()[i][j] = p.x[i][j];
  }
  m->status(static_cast<uint16_t>(p.status));
  m->iterations(static_cast<uint16_t>(std::max(0, p.iterations)));
  m->solve_ms(p.solve_ms);
  m->cost(p.cost);
  m->source(static_cast<uint16_t>(p.source));
  m->preview_steps(static_cast<int16_t>(p.preview_steps));
  for (int i = 0; i < nmpc::kMaxHorizon; ++i) m->preview_gust()[i] = p.preview_gust[i];
}

model::GustMeasurement to_gust_report(const msg::GustReport& m) {
  return model::GustMeasurement{static_cast<long>(m.sample()), m.t_s(), m.lead_s(), m.gust_mps()};
}

void from_gust_report(const model::GustMeasurement& g, msg::GustReport* m) {
  m->sample(g.seq);
  m->t_s(g.t_s);
  m->lead_s(g.lead_s);
  m->gust_mps(g.gust_mps);
}

scheme::CommandSample to_command(const msg::Command& m) {
  scheme::CommandSample c;
  c.seq = m.hdr().seq();
  c.tick = m.hdr().tick();
  c.beta_c = m.beta_c();
  c.u0 = m.u0();
  c.beta_ref = m.beta_ref();
  c.beta_d = m.beta_d();
  c.beta_f = m.beta_f();
  c.plan_age = m.plan_age();
  c.plan_tick = m.plan_tick();
  c.plan_step = m.plan_step();
  c.plan_source = m.plan_source();
  c.saturated = m.saturated();
  c.fallback = m.fallback();
  c.nonfinite = m.nonfinite();
  return c;
}

void from_command(const scheme::CommandSample& c, msg::Command* m) {
  m->beta_c(c.beta_c);
  m->u0(c.u0);
  m->beta_ref(c.beta_ref);
  m->beta_d(c.beta_d);
  m->beta_f(c.beta_f);
  m->plan_age(c.plan_age);
  m->plan_tick(c.plan_tick);
  m->plan_step(c.plan_step);
  m->plan_source(static_cast<uint16_t>(c.plan_source));
  m->saturated(c.saturated);
  m->fallback(c.fallback);
  m->nonfinite(c.nonfinite);
}

scheme::ResidueSample to_residue(const msg::Residue& m) {
  scheme::ResidueSample r;
  r.seq = m.hdr().seq();
  r.tick = m.hdr().tick();
  r.w_h = m.w_h();
  r.w_alpha = m.w_alpha();
  r.w_res_h = m.w_res_h();
  r.w_res_alpha = m.w_res_alpha();
  r.valid = m.valid();
  return r;
}

void from_residue(const scheme::ResidueSample& r, msg::Residue* m) {
  m->w_h(r.w_h);
  m->w_alpha(r.w_alpha);
  m->w_res_h(r.w_res_h);
  m->w_res_alpha(r.w_res_alpha);
  m->valid(r.valid);
}

scheme::EstimateSample to_estimate(const msg::Estimate& m) {
  scheme::EstimateSample e;
  e.seq = m.hdr().seq();
  e.tick = m.hdr().tick();
  e.w_h = m.w_h();
  e.w_alpha = m.w_alpha();
  e.valid = m.valid();
  return e;
}

void from_estimate(const scheme::EstimateSample& e, msg::Estimate* m) {
  m->w_h(e.w_h);
  m->w_alpha(e.w_alpha);
  m->valid(e.valid);
}

scheme::BoundSample to_bound(const msg::Bound& m) {
  scheme::BoundSample b;
  b.seq = m.hdr().seq();
  b.tick = m.hdr().tick();
  b.wbar = m.wbar();
  b.window_fill = m.window_fill();
  return b;
}

void from_bound(const scheme::BoundSample& b, msg::Bound* m) {
  m->wbar(b.wbar);
  m->window_fill(b.window_fill);
}

}  // namespace gustguard::dds
