#include "gustguard/bound/sliding_supremum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gustguard::bound {

SlidingSupremum::SlidingSupremum(long window) : window_(window) {
  if (window < 1) throw std::invalid_argument("sliding supremum window must be >= 1");
  ring_.resize(static_cast<std::size_t>(window));
  seen_.resize(static_cast<std::size_t>(window));
}

void SlidingSupremum::clear() {
  head_ = size_ = 0;
  has_last_ = false;
  seen_head_ = seen_size_ = 0;
}

void SlidingSupremum::advance(long k) {
  const long oldest = k - window_ + 1;  // first index still inside the window
  while (size_ > 0 && at(0).k < oldest) {
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  while (seen_size_ > 0 && seen_[seen_head_] < oldest) {
    seen_head_ = (seen_head_ + 1) % seen_.size();
    --seen_size_;
  }
}

bool SlidingSupremum::push(long k, double value) {
  if (has_last_ && k < last_k_) return false;  // out of order: not a sliding window any more
  advance(k);
  if (!std::isfinite(value)) return false;
  const bool repeated = has_last_ && k == last_k_;  // a second value for the same index
  // Newer and at least as large: the older ones can never be the supremum again. Pops from the
  // back; each value is pushed and popped at most once, hence O(1) amortised.
  while (size_ > 0 && at(size_ - 1).v <= value) --size_;
  if (size_ > 0 && at(size_ - 1).k == k) return true;  // same index, larger value already there
  // Indices in the deque are distinct and inside the window, so at most `window` of them: the
  // ring cannot overflow.
  at(size_) = Entry{k, value};
  ++size_;
  last_k_ = k;
  has_last_ = true;
  if (!repeated) {
    seen_[(seen_head_ + seen_size_) % seen_.size()] = k;
    ++seen_size_;
  }
  return true;
}

double SlidingSupremum::max() const {
  if (size_ == 0) throw std::logic_error("sliding supremum of an empty window");
  return at(0).v;
}

int SlidingSupremum::fill() const { return static_cast<int>(seen_size_); }

double supremum_abs(const std::vector<double>& values) {
  double s = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) s = std::max(s, std::fabs(v));
  }
  return s;
}

}  // namespace gustguard::bound
