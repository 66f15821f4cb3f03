#pragma once
// The per-hop latencies of a run on one clock (docs/latency.md, "Hops"; docs/architecture.md,
// "Several hosts"). Each hop subtracts its two ends' publish stamps, each on its writer's host's
// clock: state_to_plan (the plant's stamp to the worker's), plan_to_command (the worker's to
// indi's) compare the worker's host's clock with the plant's host's (indi runs with the plant),
// so with the worker on a host whose clock is theta ahead (ClockOffset: ours minus theirs) they
// read theta too long and too short. Moving the worker's stamp onto the plant's host's clock,
// t - theta, shifts every sample of a hop by the same amount: its median, p99 and max by exactly
// that. state_to_command has both ends on the plant's host and stays as it is.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gustguard::scheme {

// One worker's measurement, as its status sample carries it (NmpcStatus.clock_*).
struct WorkerClock {
  std::string worker;           // "nmpc" or "standby"
  double offset_ms = 0.0;       // [ms] its host's clock minus the plant's host's
  double uncertainty_ms = 0.0;  // [ms]
  long exchanges = 0;           // [-] 0: not measured
};

struct CorrectedHops {
  // {offset_ms, uncertainty_ms, exchanges, measured_by, hops_corrected: [...]} of the offset
  // applied; without one, {exchanges: 0 or the workers', hops_corrected: [], why}.
  nlohmann::json clock_offset;
  // `latency_ms` with each corrected hop's median, p99 and max on the plant's host's clock, its
  // `uncorrected` figures and the `clock_correction_ms` added to them beside.
  nlohmann::json latency_ms;
};

// `workers` in order of preference (the primary first). The offset applied is the first
// measured one's; none when no worker measured, or when two measured offsets differ by more than
// their uncertainties together (workers on hosts of different clocks: one shift would fit
// neither worker's plans, and the hops mix both).
CorrectedHops correct_hops(const nlohmann::json& latency_ms,
                           const std::vector<WorkerClock>& workers);

}  // namespace gustguard::scheme
