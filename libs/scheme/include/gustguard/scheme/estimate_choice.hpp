#pragma once
// Which of indi's disturbance estimates the worker of the disturbance-aware scheme solves tick k
// with (docs/architecture.md, "Estimate"). In-process, StagedScheme passes indi's estimate of
// tick k itself; over DDS indi publishes it as soon as sample 10k is in, before the command, and
// the worker keeps the newest few here. Lockstep: the worker waits until tick k's is in (ready),
// so the solve is the in-process one to the bit. Realtime: it solves when the state arrives with
// the newest estimate of a tick <= k (usually k-1's: indi's of tick k is on its way), never a
// later one.
#include <array>
#include <cstddef>

#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {

class EstimateChoice {
 public:
  // An estimate of a newer tick than the newest held (older or repeated ones: false).
  bool offer(const EstimateSample& e) {
    if (e.tick <= newest_tick_) return false;
    newest_tick_ = e.tick;
    held_[next_] = e;
    next_ = (next_ + 1) % held_.size();
    return true;
  }
  long newest_tick() const { return newest_tick_; }  // -1: none yet
  bool ready(long k) const { return newest_tick_ >= k; }

  // The estimate a solve of tick k uses: tick k's, else the newest of an earlier tick, else an
  // invalid one (a zero estimate: the nominal prediction).
  EstimateSample for_solve(long k) const {
    const EstimateSample* best = nullptr;
    for (const EstimateSample& e : held_) {
      if (e.tick >= 0 && e.tick <= k && (best == nullptr || e.tick > best->tick)) best = &e;
    }
    return best != nullptr ? *best : EstimateSample{};
  }

 private:
  std::array<EstimateSample, 8> held_{};  // ring of the newest; tick -1: empty
  std::size_t next_ = 0;
  long newest_tick_ = -1;
};

}  // namespace gustguard::scheme
