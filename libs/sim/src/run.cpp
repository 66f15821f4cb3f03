#include "gustguard/sim/run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "gustguard/model/types.hpp"
#include "gustguard/sim/plant.hpp"
#include "gustguard/sim/window_metrics.hpp"
#include "gustguard/version.hpp"

namespace gustguard::sim {

using model::rad2deg;

int Trajectory::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

std::vector<double> Trajectory::series(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::out_of_range("no column '" + name + "' in the trajectory");
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[c]);
  return v;
}

Metrics compute_metrics(const Trajectory& tr, double limit_deg) {
  Metrics m;
  const int ct = tr.column("t"), ca = tr.column("alpha"), ch = tr.column("h");
  if (tr.rows.empty()) return m;
  const double t_end = tr.rows.back()[ct];
  const double dt = tr.rows.size() > 1 ? tr.rows[1][ct] - tr.rows[0][ct] : 0.0;
  double lo = 1e300, hi = -1e300, llo = 1e300, lhi = -1e300, ls = 0, lss = 0, ln = 0;
  for (const auto& r : tr.rows) {
    const double a = rad2deg(r[ca]);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
    m.peak_plunge_m = std::max(m.peak_plunge_m, std::fabs(r[ch]));
    if (std::fabs(a) > limit_deg) m.time_above_limit_s += dt;
    if (r[ct] >= t_end - 1.0 - 1e-9) {
      llo = std::min(llo, a);
      lhi = std::max(lhi, a);
      ls += a;
      lss += a * a;
      ln += 1;
    }
  }
  m.max_pitch_deg = hi;
  m.min_pitch_deg = lo;
  m.peak_pitch_deg = std::max(std::fabs(hi), std::fabs(lo));
  m.lco_pitch_amplitude_deg = 0.5 * (lhi - llo);
  if (ln > 0)
    m.lco_rms_amplitude_deg = std::sqrt(2.0 * std::max(0.0, lss / ln - (ls / ln) * (ls / ln)));
  return m;
}

Trajectory run(const scenario::Scenario& s, scheme::ControlScheme* scheme,
               const Progress& progress) {
  std::unique_ptr<scheme::ControlScheme> owned;
  if (scheme == nullptr) {
    owned = scheme::make_scheme(s);
    scheme = owned.get();
  }
  if (s.open_ended || s.duration_s > scenario::kMaxInProcessDurationS) {
    throw std::invalid_argument(
        s.file +
        ": duration_s: the in-process runner holds the whole run in memory and takes at "
        "most 3600 s (a longer or until_stopped run is a distributed realtime run: "
        "deploy/launch.sh --clock realtime)");
  }
  Plant plant(s);
  Trajectory tr;
  tr.columns = {"t", "h", "alpha", "hdot", "alphadot", "beta", "beta_c", "gust"};
  const std::vector<std::string> extra = scheme->columns();
  tr.columns.insert(tr.columns.end(), extra.begin(), extra.end());
  const long n = s.samples();
  const long ticks_per_period = std::lround(s.controller.control_period_s / s.dt_s);
  tr.rows.reserve(static_cast<size_t>(n + 1));

  std::vector<double> extra_values(extra.size(), 0.0);
  const long progress_every = std::max(1L, n / 20);
  for (long i = 0; i <= n; ++i) {
    const double t = plant.time();
    scheme->on_sample(i, t, plant.measured());
    if (i % ticks_per_period == 0) {
      const scheme::TickOutput out = scheme->on_tick({i / ticks_per_period, i, t});
      // The actuator clamps it; the trajectory records the command applied (as the plant's
      // truth does in a distributed run).
      plant.hold(out.beta_c);
      scheme->values(&extra_values);
      extra_values.resize(extra.size(), 0.0);
    }
    const model::State& x = plant.truth();
    std::vector<double> row = {
        t, x[0], x[1], x[2], x[3], x[4], plant.command(), plant.gust_velocity()};
    row.insert(row.end(), extra_values.begin(), extra_values.end());
    tr.rows.push_back(std::move(row));
    if (i < n) plant.step();
    if (progress && (i % progress_every == 0 || i == n)) progress(static_cast<double>(i) / n);
  }
  return tr;
}

nlohmann::json summary_json(const scenario::Scenario& s, const Trajectory& tr) {
  const Metrics m = compute_metrics(tr, s.controller.tightening.limit_deg);
  WindowMetrics windows(s);
  const int ct = tr.column("t"), ca = tr.column("alpha"), cg = tr.column("gust");
  if (ct >= 0 && ca >= 0 && cg >= 0) {
    for (const auto& r : tr.rows) windows.add(r[ct], r[ca], r[cg]);
  }
  return {{"scenario", s.name},
          {"controller", s.controller.scheme},
          {"duration_s", s.duration_s},
          {"gust_amplitude_mps", s.gust.amplitude_mps},
          {"gust_frequency_hz", s.gust.frequency_hz},
          {"max_pitch_deg", m.max_pitch_deg},
          {"min_pitch_deg", m.min_pitch_deg},
          {"peak_pitch_deg", m.peak_pitch_deg},
          {"peak_plunge_m", m.peak_plunge_m},
          {"lco_pitch_amplitude_deg", m.lco_pitch_amplitude_deg},
          {"lco_rms_amplitude_deg", m.lco_rms_amplitude_deg},
          {"time_above_20deg_s", m.time_above_limit_s},
          {"windows", windows.json()}};
}

std::string now_iso8601() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t tt = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

nlohmann::json manifest_json(const scenario::Scenario& s, double wall_time_s,
                             const std::string& start_time_iso) {
#ifdef NDEBUG
  const char* build = "Release";
#else
  const char* build = "Debug";
#endif
  return {{"scenario", scenario::to_json(s)},
          {"parameters", scenario::to_json(s.params)},
          {"plant_parameters", scenario::to_json(s.plant_params())},
          {"version", GUSTGUARD_VERSION},
          {"build_type", build},
          {"host", host_name()},
          {"start_time", start_time_iso},
          {"wall_time_s", wall_time_s},
          {"runner", "gustguard-sim (in-process)"}};
}

void write_trajectory_csv(const Trajectory& tr, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  for (size_t c = 0; c < tr.columns.size(); ++c) {
    std::fprintf(f, "%s%s", c ? "," : "", tr.columns[c].c_str());
  }
  std::fputc('\n', f);
  for (const auto& r : tr.rows) {
    // Time to the microsecond, values with full precision (the distributed run is compared to
    // this one to 1e-9 rad).
    std::fprintf(f, "%.6f", r[0]);
    for (size_t c = 1; c < r.size(); ++c) std::fprintf(f, ",%.17g", r[c]);
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

void write_json(const nlohmann::json& j, const std::string& path) {
  // Write beside and rename, so that a reader never sees half a file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp);
    if (!o) throw std::runtime_error("cannot write " + path);
    o << j.dump(2) << "\n";
    if (!o) throw std::runtime_error("cannot write " + path);
  }
  std::filesystem::rename(tmp, path);
}

nlohmann::json run_to_directory(const scenario::Scenario& s, const std::string& dir,
                                const Progress& progress) {
  std::filesystem::create_directories(dir);
  const std::string start = now_iso8601();
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<scheme::ControlScheme> sch = scheme::make_scheme(s);
  const Trajectory tr = run(s, sch.get(), progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = summary_json(s, tr);
  sch->summarize(&summary);
  write_trajectory_csv(tr, dir + "/trajectory.csv");
  write_json(summary, dir + "/summary.json");
  write_json(manifest_json(s, wall, start), dir + "/manifest.json");
  return summary;
}

}  // namespace gustguard::sim
