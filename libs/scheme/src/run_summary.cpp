#include "gustguard/scheme/run_summary.hpp"

#include <algorithm>
#include <cmath>

#include "gustguard/model/types.hpp"

namespace gustguard::scheme {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void RunSummary::add_solve(nmpc::SolveStatus status, int iterations, double solve_ms) {
  solve_ms_.push_back(solve_ms);
  iterations_ += iterations;
  if (!(status == nmpc::SolveStatus::kSuccess || status == nmpc::SolveStatus::kAcceptable)) {
    ++failures_;
    if (status == nmpc::SolveStatus::kTimeLimit) ++time_limited_;
  }
}

void RunSummary::add_command(bool saturated, bool fallback) {
  ++commands_;
  saturated_ += saturated ? 1 : 0;
  fallbacks_ += fallback ? 1 : 0;
}

void RunSummary::add_residue(bool valid, double w_res_alpha) {
  if (valid && std::isfinite(w_res_alpha))
    residue_sup_ = std::max(residue_sup_, std::fabs(w_res_alpha));
}

void RunSummary::add_bound(double wbar) {
  bound_sum_ += wbar;
  bound_max_ = std::max(bound_max_, wbar);
  ++bounds_;
}

void RunSummary::add_slack(double slack_rad) { max_slack_ = std::max(max_slack_, slack_rad); }

void RunSummary::add_tick(const TickRecord& r, bool online) {
  if (r.solved) add_solve(r.status, r.iterations, r.solve_ms);
  if (r.solved && r.preview_steps >= 0) {
    ++preview_solves_;
    if (r.preview_steps == 0) ++preview_fallbacks_;
  }
  if (r.has_command) {
    add_command(r.command.saturated, r.command.fallback);
    if (r.plan_tick >= 0) add_slack(r.max_slack);
  }
  if (r.has_residue) add_residue(r.residue.valid, r.residue.w_res_alpha);
  if (online && r.has_bound) add_bound(r.bound_out);
}

void RunSummary::write(nlohmann::json* summary, bool online, double wbar_offline) const {
  nlohmann::json& s = *summary;
  const double n = static_cast<double>(solve_ms_.size());
  s["nmpc"] = {{"solves", solve_ms_.size()},
               {"failures", failures_},
               {"time_limited", time_limited_},
               {"mean_iterations", solve_ms_.empty() ? 0.0 : static_cast<double>(iterations_) / n},
               {"solve_ms_median", percentile(solve_ms_, 0.5)},
               {"solve_ms_p99", percentile(solve_ms_, 0.99)},
               {"solve_ms_max",
                solve_ms_.empty() ? 0.0 : *std::max_element(solve_ms_.begin(), solve_ms_.end())}};
  s["residue_alpha_sup"] = residue_sup_;
  s["wbar_offline"] = online ? nlohmann::json(nullptr) : nlohmann::json(wbar_offline);
  s["wbar_online_mean"] = online && bounds_ > 0 ? bound_sum_ / static_cast<double>(bounds_) : 0.0;
  s["wbar_online_max"] = online ? bound_max_ : 0.0;
  s["command_saturation_share"] =
      commands_ > 0 ? static_cast<double>(saturated_) / static_cast<double>(commands_) : 0.0;
  s["fallback_ticks"] = fallbacks_;
  s["max_slack_deg"] = model::rad2deg(max_slack_);
  if (preview_solves_ > 0) {
    s["preview"] = {{"solves", preview_solves_}, {"fallback_solves", preview_fallbacks_}};
  }
}

}  // namespace gustguard::scheme
