#include "gustguard/scheme/clock_offset_hops.hpp"

#include <cmath>

namespace gustguard::scheme {

namespace {

// The hops whose two ends are on the worker's and the plant's hosts' clocks, and the sign of the
// worker's stamp in each: state_to_plan = t_plan - t_state (+), plan_to_command = t_command -
// t_plan (-). The correction is minus the sign times the offset.
struct Hop {
  const char* name;
  double worker_sign;
};
constexpr Hop kHops[] = {{"state_to_plan", 1.0}, {"plan_to_command", -1.0}};

}  // namespace

CorrectedHops correct_hops(const nlohmann::json& latency_ms,
                           const std::vector<WorkerClock>& workers) {
  CorrectedHops out;
  out.latency_ms = latency_ms;
  const WorkerClock* use = nullptr;
  std::string why;
  for (const WorkerClock& w : workers) {
    if (w.exchanges <= 0) continue;
    if (!use) {
      use = &w;
      continue;
    }
    if (std::abs(w.offset_ms - use->offset_ms) > w.uncertainty_ms + use->uncertainty_ms) {
      why = "the workers' offsets differ beyond their uncertainties (" + use->worker + " " +
            std::to_string(use->offset_ms) + " ms, " + w.worker + " " +
            std::to_string(w.offset_ms) + " ms): their hosts' clocks differ";
      use = nullptr;
      break;
    }
  }
  if (!use) {
    long n = 0;
    for (const WorkerClock& w : workers) n += w.exchanges;
    out.clock_offset = {
        {"exchanges", n},
        {"hops_corrected", nlohmann::json::array()},
        {"why", why.empty() ? "not measured (lockstep, or no plan came back)" : why}};
    return out;
  }
  nlohmann::json corrected = nlohmann::json::array();
  for (const Hop& hop : kHops) {
    if (!latency_ms.contains(hop.name)) continue;
    const nlohmann::json& raw = latency_ms.at(hop.name);
    // No samples: the zeros stay (nothing was measured on this hop).
    if (raw.value("n", 0L) <= 0) continue;
    const double c = -hop.worker_sign * use->offset_ms;  // [ms]
    nlohmann::json& h = out.latency_ms[hop.name];
    nlohmann::json uncorrected = nlohmann::json::object();
    for (const char* q : {"median", "p99", "max"}) {
      if (!raw.contains(q)) continue;
      uncorrected[q] = raw.at(q);
      h[q] = raw.at(q).get<double>() + c;
    }
    h["uncorrected"] = uncorrected;
    h["clock_correction_ms"] = c;
    corrected.push_back(hop.name);
  }
  out.clock_offset = {{"offset_ms", use->offset_ms},
                      {"uncertainty_ms", use->uncertainty_ms},
                      {"exchanges", use->exchanges},
                      {"measured_by", use->worker},
                      {"hops_corrected", corrected}};
  return out;
}

}  // namespace gustguard::scheme
