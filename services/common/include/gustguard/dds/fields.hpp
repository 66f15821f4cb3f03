#pragma once
// Every field of every topic type, by name, for the logger's tables and CSV export and for
// gustguard-top: visit(msg, f) calls f(name, value) with value an int64_t, a double or a string,
// in declaration order, arrays flattened as name_i (plans: x_<step>_<state>).
#include <cstdint>
#include <string>

#include "gustguard_topics.h"

namespace gustguard::dds::fields {

inline const char* const kStateNames[5] = {"h", "alpha", "hdot", "alphadot", "beta"};

template <class F>
void visit(const msg::Header& h, F&& f) {
  f("version", static_cast<std::int64_t>(h.version()));
  f("seq", static_cast<std::int64_t>(h.seq()));
  f("tick", static_cast<std::int64_t>(h.tick()));
  f("sim_time_s", h.sim_time_s());
  f("publish_ns", static_cast<std::int64_t>(h.publish_ns()));
  f("flags", static_cast<std::int64_t>(h.flags()));
}

template <class F>
void visit_x(const std::array<double, 5>& x, const std::string& prefix, F&& f) {
  for (int i = 0; i < 5; ++i) f(prefix + kStateNames[i], x[i]);
}

template <class F>
void visit(const msg::State& m, F&& f) {
  visit(m.hdr(), f);
  visit_x(m.x(), "", f);
}

template <class F>
void visit(const msg::Truth& m, F&& f) {
  visit(m.hdr(), f);
  visit_x(m.x(), "", f);
  f("gust_mps", m.gust_mps());
  f("beta_c", m.beta_c());
  f("command_age_ms", m.command_age_ms());
  f("command_source", static_cast<std::int64_t>(m.command_source()));
}

template <class F>
void visit(const msg::Plan& m, F&& f) {
  visit(m.hdr(), f);
  f("horizon", static_cast<std::int64_t>(m.horizon()));
  f("step_s", m.step_s());
  f("wbar", m.wbar());
  for (int i = 0; i < 32; ++i) f("u_" + std::to_string(i), m.u()[i]);
  for (int i = 0; i < 33; ++i) visit_x(m.x()[i], "x_" + std::to_string(i) + "_", f);
  for (int i = 0; i < 32; ++i) f("alpha_lo_" + std::to_string(i), m.alpha_lo()[i]);
  for (int i = 0; i < 32; ++i) f("alpha_hi_" + std::to_string(i), m.alpha_hi()[i]);
  for (int i = 0; i < 32; ++i) f("slack_" + std::to_string(i), m.slack()[i]);
  f("status", static_cast<std::int64_t>(m.status()));
  f("iterations", static_cast<std::int64_t>(m.iterations()));
  f("solve_ms", m.solve_ms());
  f("cost", m.cost());
}

template <class F>
void visit(const msg::Command& m, F&& f) {
  visit(m.hdr(), f);
  f("beta_c", m.beta_c());
  f("u0", m.u0());
  f("beta_ref", m.beta_ref());
  f("beta_d", m.beta_d());
  f("beta_f", m.beta_f());
  f("plan_age", static_cast<std::int64_t>(m.plan_age()));
  f("plan_tick", static_cast<std::int64_t>(m.plan_tick()));
  f("plan_publish_ns", static_cast<std::int64_t>(m.plan_publish_ns()));
  f("saturated", static_cast<std::int64_t>(m.saturated()));
  f("fallback", static_cast<std::int64_t>(m.fallback()));
  f("nonfinite", static_cast<std::int64_t>(m.nonfinite()));
}

template <class F>
void visit(const msg::Residue& m, F&& f) {
  visit(m.hdr(), f);
  f("w_h", m.w_h());
  f("w_alpha", m.w_alpha());
  f("w_res_h", m.w_res_h());
  f("w_res_alpha", m.w_res_alpha());
  f("valid", static_cast<std::int64_t>(m.valid()));
}

template <class F>
void visit(const msg::Bound& m, F&& f) {
  visit(m.hdr(), f);
  f("wbar", m.wbar());
  f("window_fill", static_cast<std::int64_t>(m.window_fill()));
}

template <class F>
void visit(const msg::ServiceHealth& h, F&& f) {
  f("version", static_cast<std::int64_t>(h.version()));
  f("publish_ns", static_cast<std::int64_t>(h.publish_ns()));
  f("service_state", static_cast<std::int64_t>(h.service_state()));
  f("clock", static_cast<std::int64_t>(h.clock()));
  f("pid", static_cast<std::int64_t>(h.pid()));
  std::string host(h.host().data(), h.host().size());
  host = host.substr(0, host.find('\0'));
  f("host", host);
  f("last_seq", static_cast<std::int64_t>(h.last_seq()));
  f("samples_in", static_cast<std::int64_t>(h.samples_in()));
  f("samples_out", static_cast<std::int64_t>(h.samples_out()));
  f("rejected", static_cast<std::int64_t>(h.rejected()));
  f("deadline_misses", static_cast<std::int64_t>(h.deadline_misses()));
  f("fallbacks", static_cast<std::int64_t>(h.fallbacks()));
  f("uptime_s", h.uptime_s());
}

template <class F>
void visit(const msg::PlantStatus& m, F&& f) {
  visit(m.health(), f);
  f("overruns", static_cast<std::int64_t>(m.overruns()));
  f("command_held", static_cast<std::int64_t>(m.command_held()));
  f("command_zeroed", static_cast<std::int64_t>(m.command_zeroed()));
  f("run_wall_s", m.run_wall_s());
}

template <class F>
void visit(const msg::IndiStatus& m, F&& f) {
  visit(m.health(), f);
  f("plan_deadline_misses", static_cast<std::int64_t>(m.plan_deadline_misses()));
  f("shifted_plan_ticks", static_cast<std::int64_t>(m.shifted_plan_ticks()));
  f("fallback_ticks", static_cast<std::int64_t>(m.fallback_ticks()));
  f("unusable_plans", static_cast<std::int64_t>(m.unusable_plans()));
}

template <class F>
void visit(const msg::NmpcStatus& m, F&& f) {
  visit(m.health(), f);
  f("solves", static_cast<std::int64_t>(m.solves()));
  f("failures", static_cast<std::int64_t>(m.failures()));
  f("skipped_ticks", static_cast<std::int64_t>(m.skipped_ticks()));
  f("solve_ms_last", m.solve_ms_last());
  f("solve_ms_max", m.solve_ms_max());
}

template <class F>
void visit(const msg::BoundStatus& m, F&& f) {
  visit(m.health(), f);
  f("wbar", m.wbar());
  f("window_fill", static_cast<std::int64_t>(m.window_fill()));
  f("invalid_residues", static_cast<std::int64_t>(m.invalid_residues()));
}

template <class F>
void visit(const msg::LoggerStatus& m, F&& f) {
  visit(m.health(), f);
  f("rows", static_cast<std::int64_t>(m.rows()));
  f("seq_gaps", static_cast<std::int64_t>(m.seq_gaps()));
  f("pending_rows", static_cast<std::int64_t>(m.pending_rows()));
}

}  // namespace gustguard::dds::fields
