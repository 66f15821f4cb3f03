#include "gustguard/sim/window_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "gustguard/model/types.hpp"

namespace gustguard::sim {

double summary_window_s(const scenario::Scenario& s) {
  if (s.summary_window_s > 0.0) return s.summary_window_s;
  if (s.gust.repeats()) return s.gust.repeat_s;
  return 60.0;
}

WindowMetrics::WindowMetrics(double window_s, double dt_s, double limit_deg)
    : window_s_(window_s), dt_s_(dt_s), limit_deg_(limit_deg) {}

WindowMetrics::WindowMetrics(const scenario::Scenario& s)
    : WindowMetrics(summary_window_s(s), s.dt_s, s.controller.tightening.limit_deg) {}

void WindowMetrics::add(double t, double alpha_rad, double gust_mps) {
  // The row's window from its sample time (half a step of slack: t is k dt to rounding).
  const long k = static_cast<long>(std::floor((t + 0.5 * dt_s_) / window_s_));
  if (k != index_) {
    if (index_ >= 0) close();
    index_ = k;
    open_ = WindowFigures{};
    open_.t_start_s = t;
    tail_.clear();
  }
  const double a = model::rad2deg(alpha_rad);
  open_.t_end_s = t;
  ++open_.rows;
  open_.peak_pitch_deg = std::max(open_.peak_pitch_deg, std::fabs(a));
  open_.peak_gust_mps = std::max(open_.peak_gust_mps, std::fabs(gust_mps));
  // compute_metrics' rule: each row above the limit counts a step.
  if (std::fabs(a) > limit_deg_) open_.time_above_limit_s += dt_s_;
  tail_.emplace_back(t, a);
  while (!tail_.empty() && tail_.front().first < t - 1.0 - 1e-9) tail_.pop_front();
}

WindowFigures WindowMetrics::last_second() const {
  WindowFigures w = open_;
  double lo = 1e300, hi = -1e300, sum = 0.0, sum2 = 0.0;
  for (const auto& [t, a] : tail_) {
    lo = std::min(lo, a);
    hi = std::max(hi, a);
    sum += a;
    sum2 += a * a;
  }
  if (!tail_.empty()) {
    const double n = static_cast<double>(tail_.size());
    w.lco_pitch_amplitude_deg = 0.5 * (hi - lo);
    w.lco_rms_amplitude_deg = std::sqrt(2.0 * std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  }
  return w;
}

void WindowMetrics::close() { done_.push_back(last_second()); }

std::vector<WindowFigures> WindowMetrics::windows() const {
  std::vector<WindowFigures> all = done_;
  if (index_ >= 0) all.push_back(last_second());
  return all;
}

nlohmann::json WindowMetrics::json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const WindowFigures& w : windows()) {
    list.push_back({{"t_start_s", w.t_start_s},
                    {"t_end_s", w.t_end_s},
                    {"rows", w.rows},
                    {"peak_pitch_deg", w.peak_pitch_deg},
                    {"lco_pitch_amplitude_deg", w.lco_pitch_amplitude_deg},
                    {"lco_rms_amplitude_deg", w.lco_rms_amplitude_deg},
                    {"time_above_20deg_s", w.time_above_limit_s},
                    {"peak_gust_mps", w.peak_gust_mps}});
  }
  return {{"window_s", window_s_}, {"windows", list}};
}

}  // namespace gustguard::sim
