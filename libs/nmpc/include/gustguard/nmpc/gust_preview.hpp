#pragma once
// The worker's record of a gust sensor's reports (model::GustSensor, the preview topic over DDS):
// what the prediction of DisturbanceLaw::kPreview knows of the gust ahead (docs/nmpc.md,
// "Preview of the gust"). A report taken at time t_i says what reaches the wing at t_i + lead;
// between reports the gust is taken as linear. Fixed capacity, so adding allocates nothing.
#include <array>

#include "gustguard/model/gust_sensor.hpp"

namespace gustguard::nmpc {

class GustPreview {
 public:
  // Reports newer than the newest held (by seq); an older or repeated one is ignored (false).
  // When full, the oldest report goes.
  bool add(const model::GustMeasurement& m);
  void clear() { size_ = 0; }

  bool empty() const { return size_ == 0; }
  // The newest report's sample (empty(): none; may be before 0, the sensor's first reports).
  long newest_seq() const { return at(size_ - 1).seq; }
  // [s] The latest wing time the reports cover: the newest report's time plus its lead.
  double reach_s() const;
  // The gust at the wing at time t [s] from the reports: false when t is outside what they cover
  // (after reach_s(), or before the oldest report's time plus lead). With a smoothing window,
  // the mean of the reports within half of it either side of t (those there are near the ends):
  // a preview has the reports after t too, so its noise can be averaged without a lag.
  bool gust_at(double t, double* gust_mps) const;
  void set_smoothing(double window_s) { half_window_s_ = 0.5 * window_s; }
  // A previewed gust within deadband_mps [m/s] of still air is still air, and the rest is
  // moved towards zero by as much: the sensor's noise in calm air does not move the flap.
  void set_deadband(double deadband_mps) { deadband_mps_ = deadband_mps; }

  static constexpr int kCapacity = 4096;  // a 1 s lead at 1 kHz with room to spare

 private:
  const model::GustMeasurement& at(int i) const { return ring_[(head_ + i) % kCapacity]; }

  std::array<model::GustMeasurement, kCapacity> ring_{};
  int head_ = 0;  // index of the oldest
  int size_ = 0;
  double half_window_s_ = 0.0;  // [s]
  double deadband_mps_ = 0.0;   // [m/s]
  bool value_at(double t, double* gust_mps) const;
};

}  // namespace gustguard::nmpc
