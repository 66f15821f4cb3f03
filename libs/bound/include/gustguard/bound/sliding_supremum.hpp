#pragma once
// The online bound (paper eq. 16): the supremum of a signal over the last `window` indices,
// sup { v_j : k - window < j <= k }, updated in O(1) amortised per sample with a monotonic deque
// (values strictly decreasing from front to back: a value that a newer, larger one dominates can
// never be the maximum again). The deque lives in a ring buffer sized at construction, so a
// push never allocates.
#include <cstddef>
#include <vector>

namespace gustguard::bound {

class SlidingSupremum {
 public:
  // window >= 1: the number of consecutive indices (ticks) the supremum spans.
  explicit SlidingSupremum(long window);

  long window() const { return window_; }

  // A value at index k. Indices must not decrease (gaps are indices without a value; a second
  // value at the same index counts as one). A non-finite value, or an index older than the last,
  // is ignored and returns false: it must not become a bound.
  bool push(long k, double value);
  // Drops values older than the window that ends at index k (push does this for its own k).
  void advance(long k);

  bool empty() const { return size_ == 0; }
  double max() const;  // the supremum over the window; requires !empty()
  int fill() const;    // values in the window

  void clear();

 private:
  struct Entry {
    long k;
    double v;
  };
  Entry& at(std::size_t i) { return ring_[(head_ + i) % ring_.size()]; }
  const Entry& at(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }

  long window_;
  std::vector<Entry> ring_;  // monotonic deque, capacity = window
  std::size_t head_ = 0, size_ = 0;
  std::vector<long> seen_;  // ring of the indices pushed, for fill()
  std::size_t seen_head_ = 0, seen_size_ = 0;
  long last_k_ = 0;  // last index pushed, if has_last_
  bool has_last_ = false;
};

// The offline supremum (paper eq. 15): max |v| over a run, ignoring non-finite values; 0 for none.
double supremum_abs(const std::vector<double>& values);

}  // namespace gustguard::bound
