#include "gustguard/nmpc/gust_preview.hpp"

#include <algorithm>
#include <cmath>

namespace gustguard::nmpc {

bool GustPreview::add(const model::GustMeasurement& m) {
  if (!empty() && m.seq <= newest_seq()) return false;
  if (size_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  ring_[(head_ + size_) % kCapacity] = m;
  ++size_;
  return true;
}

double GustPreview::reach_s() const {
  if (empty()) return -1.0e300;
  const model::GustMeasurement& n = at(size_ - 1);
  return n.t_s + n.lead_s;
}

bool GustPreview::gust_at(double t, double* gust_mps) const {
  if (!value_at(t, gust_mps)) return false;
  if (deadband_mps_ > 0.0) {
    const double m = std::max(std::fabs(*gust_mps) - deadband_mps_, 0.0);  // [m/s]
    *gust_mps = std::copysign(m, *gust_mps);
  }
  return true;
}

bool GustPreview::value_at(double t, double* gust_mps) const {
  if (empty()) return false;
  const model::GustMeasurement& o = at(0);
  if (t < o.t_s + o.lead_s || t > reach_s()) return false;
  // The newest report at or before t (binary search over the reports' wing times).
  int lo = 0, hi = size_ - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    const model::GustMeasurement& m = at(mid);
    if (m.t_s + m.lead_s <= t) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  if (half_window_s_ > 0.0) {
    // From the first report inside the window to the last one.
    int i = lo;
    while (i > 0 && at(i - 1).t_s + at(i - 1).lead_s >= t - half_window_s_) --i;
    double sum = 0.0;  // [m/s]
    int n = 0;
    for (; i < size_ && at(i).t_s + at(i).lead_s <= t + half_window_s_; ++i, ++n) {
      sum += at(i).gust_mps;
    }
    *gust_mps = n > 0 ? sum / n : at(lo).gust_mps;
    return true;
  }
  const model::GustMeasurement& a = at(lo);
  if (lo == size_ - 1) {
    *gust_mps = a.gust_mps;
    return true;
  }
  const model::GustMeasurement& b = at(lo + 1);
  const double ta = a.t_s + a.lead_s, tb = b.t_s + b.lead_s;  // [s]
  const double f = tb > ta ? (t - ta) / (tb - ta) : 0.0;
  *gust_mps = a.gust_mps + f * (b.gust_mps - a.gust_mps);
  return true;
}

}  // namespace gustguard::nmpc
