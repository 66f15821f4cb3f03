#pragma once
// A run's figures over consecutive windows as well as over the whole run: for a long or
// open-ended run (a gust repeated every few minutes, a day in realtime) the whole-run peak says
// only the worst moment and the LCO figure only the last second; each window says how that
// stretch went. Windows are [k W, (k+1) W) of the run's time, the last one shorter when the run
// ends inside it. Constant memory while rows come (the last second of pitch for the LCO figure);
// the output holds one entry per window (about 150 bytes: a week at 60 s windows is 1.5 MB).
#include <deque>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::sim {

struct WindowFigures {
  double t_start_s = 0.0, t_end_s = 0.0;  // [s] first and last row of the window
  long rows = 0;
  double peak_pitch_deg = 0.0;           // [deg] max |alpha| in the window
  double lco_pitch_amplitude_deg = 0.0;  // [deg] half peak-to-peak over its last second
  double lco_rms_amplitude_deg = 0.0;    // [deg] sqrt(2) x RMS about the mean, same second
  double time_above_limit_s = 0.0;       // [s] |alpha| above the limit
  double peak_gust_mps = 0.0;            // [m/s] max |gust| in the window
};

// The window length a scenario asks for (summary.window_s; else its gust's period when the gust
// repeats, else 60 s).
double summary_window_s(const scenario::Scenario& s);

class WindowMetrics {
 public:
  WindowMetrics(double window_s, double dt_s, double limit_deg);
  explicit WindowMetrics(const scenario::Scenario& s);
  // One trajectory row: [s], [rad], [m/s]. Rows in time order; a gap is skipped over.
  void add(double t, double alpha_rad, double gust_mps);
  std::vector<WindowFigures> windows() const;  // the last (open) window included
  // {"window_s": W, "windows": [{t_start_s, t_end_s, rows, peak_pitch_deg, ...}, ...]}
  nlohmann::json json() const;

 private:
  void close();
  WindowFigures last_second() const;

  double window_s_, dt_s_, limit_deg_;
  long index_ = -1;  // the open window
  WindowFigures open_;
  std::vector<WindowFigures> done_;
  std::deque<std::pair<double, double>> tail_;  // (t [s], alpha [deg]) of the last second
};

}  // namespace gustguard::sim
