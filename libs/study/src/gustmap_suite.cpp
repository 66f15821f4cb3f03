// `--suite gustmap`: every scheme over gust amplitude x frequency, and per frequency the largest
// amplitude each keeps within the pitch limit, by bisection (assuming, as the map shows, that a
// scheme that holds an amplitude holds every smaller one).
#include <map>

#include "gustguard/study/suite.hpp"
#include "report.hpp"
#include "runner.hpp"

namespace gustguard::study {

using nlohmann::json;
using scenario::Scenario;
using namespace detail;

nlohmann::json run_gustmap_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, false);
  const BaseScenarios& b = ctx.base;
  std::map<std::string, Scenario> base = {{"open_loop", b.open_loop},
                                          {"nmpc", b.nmpc_100hz},
                                          {"robust_nmpc", b.robust_nmpc},
                                          {"indi_robust_nmpc", b.indi_robust_nmpc},
                                          {"indi_robust_nmpc_online", b.indi_robust_nmpc_online},
                                          {"disturbance_aware_nmpc", b.disturbance_aware_nmpc}};
  const double limit = base["open_loop"].controller.tightening.limit_deg;
  // Long enough for the gust and the peak that follows it.
  auto make = [&](const std::string& scheme, double A, double f) {
    Scenario s = base.at(scheme);
    s.name = scheme + fmt("_A%g", A) + fmt("_f%g", f);
    s.gust.amplitude_mps = A;
    s.gust.frequency_hz = f;
    s.duration_s = o.quick ? s.gust.start_s + 1.0 / f + 0.5 : s.gust.start_s + 1.0 / f + 1.5;
    return s;
  };
  std::vector<Case> grid;
  for (const std::string& sc : o.map_schemes) {
    for (double f : o.map_frequencies) {
      for (double A : o.map_amplitudes)
        grid.push_back({sc + fmt("_A%g", A) + fmt("_f%g", f), make(sc, A, f), false, false});
    }
  }
  log("gust map: " + std::to_string(grid.size()) + " runs");
  const std::vector<json> rg = run_cases(grid, o, "", log, "gust map");
  json cells = json::array();
  for (size_t i = 0; i < grid.size(); ++i) {
    const json& s = rg[i]["summary"];
    cells.push_back(
        {{"scheme", o.map_schemes[i / (o.map_frequencies.size() * o.map_amplitudes.size())]},
         {"amplitude_mps", grid[i].s.gust.amplitude_mps},
         {"frequency_hz", grid[i].s.gust.frequency_hz},
         {"peak_pitch_deg", s["peak_pitch_deg"]},
         {"time_above_20deg_s", s["time_above_20deg_s"]},
         {"lco_pitch_amplitude_deg", s["lco_pitch_amplitude_deg"]}});
  }
  // Bisection, all (scheme, frequency) chains advanced together so that both cores are busy.
  struct Chain {
    std::string scheme;
    double f, lo, hi;
  };
  std::vector<Chain> chains;
  for (const std::string& sc : o.map_schemes) {
    for (double f : o.map_frequencies) chains.push_back({sc, f, 0.0, o.bisection_max_mps});
  }
  int round = 0;
  while (true) {
    std::vector<Case> cs;
    std::vector<size_t> which;
    for (size_t i = 0; i < chains.size(); ++i) {
      if (chains[i].hi - chains[i].lo <= o.bisection_tol_mps) continue;
      const double mid = 0.5 * (chains[i].lo + chains[i].hi);
      cs.push_back({"bisect", make(chains[i].scheme, mid, chains[i].f), false, false});
      which.push_back(i);
    }
    if (cs.empty()) break;
    ++round;
    const std::vector<json> rr = run_cases(cs, o, "", log, fmt("bisection round %.0f", round));
    for (size_t j = 0; j < cs.size(); ++j) {
      Chain& c = chains[which[j]];
      const bool holds = rr[j]["summary"]["peak_pitch_deg"].get<double>() <= limit;
      (holds ? c.lo : c.hi) = cs[j].s.gust.amplitude_mps;
    }
  }
  // Per frequency, one entry per scheme (the report's table order).
  json largest = json::array();
  for (size_t fi = 0; fi < o.map_frequencies.size(); ++fi) {
    for (size_t si = 0; si < o.map_schemes.size(); ++si) {
      const Chain& c = chains[si * o.map_frequencies.size() + fi];
      largest.push_back(
          {{"scheme", c.scheme}, {"frequency_hz", c.f}, {"largest_amplitude_mps", c.lo}});
    }
  }
  const double wall = ctx.run.elapsed_s();
  json summary = {{"suite", "gustmap"},
                  {"limit_deg", limit},
                  {"amplitudes_mps", o.map_amplitudes},
                  {"frequencies_hz", o.map_frequencies},
                  {"schemes", o.map_schemes},
                  {"cells", cells},
                  {"largest_amplitude", largest},
                  {"bisection_rounds", round},
                  {"wall_s", wall}};
  write_outputs(o, "gustmap", summary, base["indi_robust_nmpc"], wall, ctx.run.start,
                gustmap_report(summary, o), log);
  return summary;
}

}  // namespace gustguard::study
