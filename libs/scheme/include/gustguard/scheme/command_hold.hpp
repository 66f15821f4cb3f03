#pragma once
// What the plant applies each step (docs/architecture.md, "Stale and bad inputs"): in lockstep
// command k over samples 10k+1 .. 10k+10; in realtime the newest command (zero-order hold) while
// it is fresh (1.5 control periods), held but counted while it is stale, and zero deflection,
// counted, once it is older than realtime.command_hold_ms. Before the first command the hold
// counts from the start of the run. The plant service and the in-process runner apply it here.
#include <cstdint>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scheme {

class CommandHold {
 public:
  // Truth.command_source: where the applied command came from.
  enum class Source : int { kNone = 0, kFresh = 1, kHeld = 2, kZeroed = 3 };
  struct Applied {
    double beta_c = 0.0;  // [rad] inside the actuator's limits, finite
    double age_ms = 0.0;  // [ms] wall-clock age of the command (0 in lockstep)
    Source source = Source::kNone;
  };

  explicit CommandHold(const scenario::Scenario& s);

  // Command `tick` with flap command beta_c [rad], received at rx_ns (wall clock). Only a newer
  // tick replaces the one held; false otherwise.
  bool offer(long tick, double beta_c, std::uint64_t rx_ns);
  long newest_tick() const { return tick_; }  // -1: none yet

  // Lockstep: the held command as it is (open loop: none, zero).
  Applied lockstep() const;
  // Realtime, at wall time now_ns of a run that started at start_ns: counts held and zeroed.
  Applied realtime(std::uint64_t now_ns, std::uint64_t start_ns);

  std::uint64_t held() const { return held_; }      // samples with a stale command held
  std::uint64_t zeroed() const { return zeroed_; }  // samples zeroed after the hold

  // The command the actuator can take: finite (else 0) and within +-beta_max. [rad]
  static double limited(double beta_c, double beta_max);

 private:
  bool closed_loop_;
  double beta_max_;  // [rad]
  double fresh_ns_;  // [ns] 1.5 control periods
  double hold_ns_;   // [ns] realtime.command_hold_ms
  long tick_ = -1;
  double beta_ = 0.0;  // [rad]
  std::uint64_t rx_ns_ = 0;
  std::uint64_t held_ = 0, zeroed_ = 0;
};

}  // namespace gustguard::scheme
