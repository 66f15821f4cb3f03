// The bound monitor's stage (architecture.md): folds each residue into the sliding window of
// eq. 16 and gives the bound the next tick's tightening uses.
#include <algorithm>
#include <cmath>
#include <memory>

#include "gustguard/bound/sliding_supremum.hpp"
#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {
namespace {

class BoundStageImpl final : public BoundStage {
 public:
  explicit BoundStageImpl(const scenario::Scenario& s)
      : window_(std::max(1L, std::lround(s.bound.window_s / s.controller.control_period_s))),
        initial_(s.bound.initial_wbar) {}

  BoundSample on_residue(const ResidueSample& r) override {
    // Invalid residues (filter not settled, non-finite) only move the window on in time.
    if (r.valid) {
      window_.push(r.tick, std::fabs(r.w_res_alpha));
    } else {
      window_.advance(r.tick);
    }
    BoundSample b;
    b.seq = r.seq;
    b.tick = r.tick;
    b.wbar = window_.empty() ? initial_ : window_.max();  // [rad/s^2]
    b.window_fill = window_.fill();
    return b;
  }

  double initial() const override { return initial_; }

 private:
  bound::SlidingSupremum window_;  // over ticks: window_s / control period of them
  double initial_;                 // [rad/s^2]
};

}  // namespace

std::unique_ptr<BoundStage> make_bound_stage(const scenario::Scenario& s) {
  return std::make_unique<BoundStageImpl>(s);
}

}  // namespace gustguard::scheme
