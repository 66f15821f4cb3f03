#include "gustguard/model/gust_sensor.hpp"

#include <cmath>

namespace gustguard::model {

GustSensor::GustSensor(const GustSensorConfig& c, const Gust& gust, double dt_s)
    : c_(c),
      gust_(gust),
      dt_(dt_s),
      // The exact discretisation of dy/dt = (g - y) / T over one sample with g held.
      a_(c.bandwidth_hz > 0.0 ? 1.0 - std::exp(-dt_s * 2.0 * kPi * c.bandwidth_hz) : 1.0),
      rng_(c.seed) {}

bool GustSensor::sample(long i, GustMeasurement* m) {
  const double t = static_cast<double>(i) * dt_;      // [s]
  const double seen = gust_.velocity(t + c_.lead_s);  // [m/s] the gust at the sensor now
  y_ += a_ * (seen - y_);
  // Every sample draws, reported or not, so that the noise of a report does not depend on the
  // rate or the outage before it.
  const double noise = c_.noise_std_mps > 0.0 ? c_.noise_std_mps * normal_(rng_) : 0.0;
  if (!reports_at(i)) return false;
  *m = GustMeasurement{i, t, c_.lead_s, y_ + noise};
  return true;
}

bool GustSensor::reports_at(long i) const {
  const long p = c_.period_samples;
  if (((i % p) + p) % p != 0) return false;
  const double t = static_cast<double>(i) * dt_;  // [s]
  return !(c_.outage_s > 0.0 && t >= c_.outage_start_s && t < c_.outage_start_s + c_.outage_s);
}

long GustSensor::newest_report_through(long seq) const {
  const long p = c_.period_samples, first = first_sample();
  // Down from the last sample on the period: at most an outage's worth of periods.
  for (long i = seq - (((seq % p) + p) % p); i >= first; i -= p) {
    if (reports_at(i)) return i;
  }
  return first - 1;
}

}  // namespace gustguard::model
