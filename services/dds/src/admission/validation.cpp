#include "gustguard/dds/admission/validation.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "gustguard/dds/io/fields.hpp"
#include "gustguard/nmpc/plan.hpp"

namespace gustguard::dds {

// The checks look at the members that can be out of range; the lists of every member, which fail
// the build when the IDL changes, are with the code that sets each one: the data types' in
// convert.cpp, ServiceHealth's in node.cpp (Node::fill).

namespace {

// The state's element names as the IDL gives them (kNxNames): State's columns after the header.
std::string_view state_name(int i) {
  return fields::Info<msg::State>::kColumns[fields::Info<msg::Header>::kColumns.size() + i].name;
}

std::string within(double v, double limit, std::string_view what) {
  if (!std::isfinite(v)) return fmt::format("{} is not finite", what);
  if (std::fabs(v) > limit) return fmt::format("{} = {} outside +-{}", what, v, limit);
  return {};
}
std::string within(double v, double lo, double hi, std::string_view what) {
  if (!std::isfinite(v)) return fmt::format("{} is not finite", what);
  if (v < lo || v > hi) return fmt::format("{} = {} outside [{}, {}]", what, v, lo, hi);
  return {};
}
std::string check_x(const std::array<double, model::kNx>& x,
                    const std::array<double, model::kNx>& limit, std::string_view what) {
  for (int i = 0; i < model::kNx; ++i) {
    std::string why = within(x[i], limit[i], fmt::format("{}.{}", what, state_name(i)));
    if (!why.empty()) return why;
  }
  return {};
}
#define GG_CHECK(expr)              \
  do {                              \
    std::string why_ = (expr);      \
    if (!why_.empty()) return why_; \
  } while (0)

bool usable(std::uint16_t status) {
  const auto st = static_cast<nmpc::SolveStatus>(status);
  return st == nmpc::SolveStatus::kSuccess || st == nmpc::SolveStatus::kAcceptable;
}
}  // namespace

std::string check(const msg::Header& h, const Envelope& e) {
  if (h.version() != msg::kIdlVersion) {
    return fmt::format("IDL version {} (this build speaks {})", h.version(), msg::kIdlVersion);
  }
  if (h.seq() < 0) return fmt::format("seq {} < 0", h.seq());
  // The plant stamps sample seq with t = seq dt; 1 us allows any rounding of a product.
  const double t = static_cast<double>(h.seq()) * e.dt_s;
  GG_CHECK(within(h.sim_time_s(), t - 1e-6, t + 1e-6, "sim_time_s (seq dt)"));
  return {};
}

std::string check(const msg::State& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  return check_x(m.x(), e.measured, "x");
}

std::string check(const msg::Truth& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  GG_CHECK(check_x(m.x(), e.truth, "x"));
  GG_CHECK(within(m.gust_mps(), 0.0, e.gust_max, "gust_mps"));
  GG_CHECK(within(m.beta_c(), e.beta_max, "beta_c"));
  GG_CHECK(within(m.command_age_ms(), 0.0, 1.0e9, "command_age_ms"));
  if (m.command_source() > 3) return fmt::format("command_source {} unknown", m.command_source());
  return {};
}

std::string check(const msg::Plan& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  if (m.horizon() != e.horizon) {
    return fmt::format("horizon {} (this run's worker plans over {})", m.horizon(), e.horizon);
  }
  if (m.status() > static_cast<uint16_t>(nmpc::kLastSolveStatus)) {
    return fmt::format("status {} unknown", m.status());
  }
  if (!(std::fabs(m.step_s() - e.step_s) <= 1e-12 * e.step_s)) {
    return fmt::format("step_s {} (this run's worker steps {})", m.step_s(), e.step_s);
  }
  GG_CHECK(within(m.wbar(), 0.0, e.wbar_max, "wbar"));
  GG_CHECK(within(m.w_h(), e.disturbance[0], "w_h"));
  GG_CHECK(within(m.w_alpha(), e.disturbance[1], "w_alpha"));
  if (m.iterations() > e.max_iterations) {
    return fmt::format("iterations {} > Ipopt's limit {}", m.iterations(), e.max_iterations);
  }
  GG_CHECK(within(m.solve_ms(), 0.0, 1.0e9, "solve_ms"));
  if (!std::isfinite(m.cost())) return "cost is not finite";
  // What the prediction took from a gust preview: only a run with a sensor has any.
  if (m.preview_steps() < -1 || m.preview_steps() > m.horizon() ||
      (m.preview_steps() > 0 && !e.preview)) {
    return fmt::format("preview_steps {} (horizon {}, {} gust preview)", m.preview_steps(),
                       m.horizon(), e.preview ? "a" : "no");
  }
  for (int i = 0; i < m.preview_steps(); ++i) {
    GG_CHECK(within(m.preview_gust()[i], e.preview_gust_max, "preview_gust"));
  }
  // A failed solve's numbers are not used; a usable one's must all be sound.
  if (usable(m.status())) {
    GG_CHECK(check_x(m.x()[0], e.prediction, "x*_0"));
    for (int i = 0; i < m.horizon(); ++i) {
      GG_CHECK(within(m.u()[i], e.beta_max, "u*"));
      GG_CHECK(check_x(m.x()[i + 1], e.prediction, "x*"));
      GG_CHECK(within(m.alpha_lo()[i], e.pitch_limit, "alpha_lo"));
      GG_CHECK(within(m.alpha_hi()[i], e.pitch_limit, "alpha_hi"));
      if (m.alpha_lo()[i] > m.alpha_hi()[i]) return "alpha_lo > alpha_hi";
      // The pitch slack is how far x*'s pitch leaves the tightened bounds.
      GG_CHECK(within(m.slack()[i], -1e-6, e.prediction[model::kAlpha] + e.pitch_limit, "slack"));
    }
  }
  return {};
}

std::string check(const msg::Command& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  GG_CHECK(within(m.beta_c(), e.beta_max, "beta_c"));
  // u0 and beta_ref come from a plan (or are the safe law's): inside the plan's envelope.
  GG_CHECK(within(m.u0(), e.beta_max, "u0"));
  GG_CHECK(within(m.beta_ref(), e.prediction[model::kBeta], "beta_ref"));
  GG_CHECK(within(m.beta_d(), e.beta_d_max, "beta_d"));
  GG_CHECK(within(m.beta_f(), e.measured[model::kBeta], "beta_f"));
  if (m.plan_age() < 0) return "plan_age < 0";
  return {};
}

std::string check(const msg::Residue& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  if (!m.valid()) return {};  // an unsettled estimate's numbers are not used
  GG_CHECK(within(m.w_h(), e.disturbance[0], "w_h"));
  GG_CHECK(within(m.w_alpha(), e.disturbance[1], "w_alpha"));
  GG_CHECK(within(m.w_res_h(), e.residue[0], "w_res_h"));
  return within(m.w_res_alpha(), e.residue[1], "w_res_alpha");
}

std::string check(const msg::Estimate& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  if (!m.valid()) return {};  // an unsettled estimate's numbers are not used
  GG_CHECK(within(m.w_h(), e.disturbance[0], "w_h"));
  return within(m.w_alpha(), e.disturbance[1], "w_alpha");
}

std::string check(const msg::GustReport& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  if (!e.preview) return "a gust report in a run without sensors.gust_preview";
  if (m.hdr().tick() != -1)
    return fmt::format("tick {} (a gust report has none: -1)", m.hdr().tick());
  // Reported on the way to the sample the sensor stepped to, from its first one on.
  if (m.sample() > m.hdr().seq() || m.sample() < e.preview_first_sample) {
    return fmt::format("sample {} outside [{}, seq {}]", m.sample(), e.preview_first_sample,
                       m.hdr().seq());
  }
  const double t = static_cast<double>(m.sample()) * e.dt_s;  // [s]
  GG_CHECK(within(m.t_s(), t - 1e-6, t + 1e-6, "t_s (sample dt)"));
  if (!(std::fabs(m.lead_s() - e.preview_lead_s) <= 1e-9)) {
    return fmt::format("lead_s {} (this run's sensor leads by {})", m.lead_s(), e.preview_lead_s);
  }
  return within(m.gust_mps(), e.preview_gust_max, "gust_mps");
}

std::string check(const msg::Bound& m, const Envelope& e) {
  GG_CHECK(check(m.hdr(), e));
  GG_CHECK(within(m.wbar(), 0.0, e.wbar_max, "wbar"));
  if (m.window_fill() < 0 || m.window_fill() > e.window_fill_max) {
    return fmt::format("window_fill {} outside 0..{}", m.window_fill(), e.window_fill_max);
  }
  return {};
}

std::string check(const msg::ServiceHealth& h) {
  if (h.version() != msg::kIdlVersion) {
    return fmt::format("IDL version {} (this build speaks {})", h.version(), msg::kIdlVersion);
  }
  if (h.service_state() > 4) return fmt::format("service_state {} unknown", h.service_state());
  if (h.clock() > 1) return fmt::format("clock {} unknown", h.clock());
  GG_CHECK(within(h.uptime_s(), 0.0, 1.0e9, "uptime_s"));
  return {};
}

bool Rejections::accept(const std::string& topic_name, long long seq, const std::string& why) {
  if (why.empty()) return true;
  ++count_;
  if (count_ <= 10 || count_ % 1000 == 0) {
    spdlog::warn("{}: rejected {} sample seq {}: {} ({} rejected so far)", service_, topic_name,
                 seq, why, count_);
  }
  return false;
}

}  // namespace gustguard::dds
