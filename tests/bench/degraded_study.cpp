// gustguard-study-degraded: what the wing side does when the NMPC worker is lost. Runs each
// scenario in-process with a worker whose solves fail from tick L on (scheme::LostWorker: indi
// shifts the last plan for realtime.plan_max_age_ms, then takes the degraded law of the
// scenario's `degraded` section), for each candidate law and several L, and prints the LCO
// amplitude of the last second and the peak pitch. The figures behind docs/indi.md's choice.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/lost_worker.hpp"
#include "gustguard/scheme/staged_scheme.hpp"
#include "gustguard/sim/run.hpp"

using namespace gustguard;

namespace {

nlohmann::json run(scenario::Scenario s, const std::string& law, double r_scale, long lost_at) {
  s.degraded.law = law;
  s.degraded.input_weight_scale = r_scale;
  scheme::StagedScheme sch(s, std::make_unique<scheme::LostWorker>(s, lost_at),
                           scheme::make_indi_stage(s), scheme::make_bound_stage(s));
  const sim::Trajectory tr = sim::run(s, &sch);
  nlohmann::json j = sim::summary_json(s, tr);
  sch.summarize(&j);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gustguard-study-degraded: the degraded law when the NMPC worker is lost"};
  std::vector<std::string> paths = {"deploy/scenarios/indi_robust_nmpc_online_g4.yaml"};
  std::vector<long> lost = {0, 30, 60, 150};
  std::vector<double> r_scales = {0.1, 1.0, 3.0, 10.0, 30.0, 100.0};
  app.add_option("--scenario", paths, "scenarios")->delimiter(',');
  app.add_option("--lost-at", lost, "ticks at which the worker is lost")->delimiter(',');
  app.add_option("--r-scale", r_scales, "LQR input-weight scales (degraded.input_weight_scale)")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  for (const std::string& path : paths) {
    const scenario::Scenario s = scenario::load_scenario(path);
    scenario::Scenario open = s;
    open.controller.scheme = "open_loop";
    const nlohmann::json ol = sim::summary_json(open, sim::run(open));
    const nlohmann::json ok = run(s, s.degraded.law, s.degraded.input_weight_scale, 1L << 40);
    std::printf(
        "\n%s (%.1f s): open loop peak %.3f deg, LCO %.3f deg; worker never lost: peak %.3f "
        "deg, LCO %.4f deg\n\nLCO amplitude over the last second (deg) with the worker lost at "
        "tick L, and the highest peak pitch of the row:\n\n| degraded law |",
        s.name.c_str(), s.duration_s, ol["peak_pitch_deg"].get<double>(),
        ol["lco_pitch_amplitude_deg"].get<double>(), ok["peak_pitch_deg"].get<double>(),
        ok["lco_pitch_amplitude_deg"].get<double>());
    for (long l : lost) std::printf(" L = %ld |", l);
    std::printf(" peak (deg) |\n|---|");
    for (size_t i = 0; i <= lost.size(); ++i) std::printf("---|");
    std::printf("\n");
    std::vector<std::pair<std::string, double>> laws = {{"zero_plan", 1.0}};
    for (double r : r_scales) laws.emplace_back("lqr", r);
    for (const auto& [law, r] : laws) {
      if (law == "lqr")
        std::printf("| lqr, input weight x%g |", r);
      else
        std::printf("| %s |", law.c_str());
      double peak = 0.0;
      for (long l : lost) {
        const nlohmann::json j = run(s, law, r, l);
        std::printf(" %.4f |", j["lco_pitch_amplitude_deg"].get<double>());
        peak = std::max(peak, j["peak_pitch_deg"].get<double>());
      }
      std::printf(" %.3f |\n", peak);
    }
  }
  return 0;
}
