#include "gustguard/dds/run/command_line.hpp"

#include <spdlog/spdlog.h>

namespace gustguard::dds {

void add_service_options(CLI::App& app, ServiceOptions& opt, bool need_scenario, bool& check_only) {
  auto* sc = app.add_option("--scenario", opt.scenario_path, "scenario YAML file");
  if (need_scenario) sc->required();
  app.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--clock", opt.clock_name, "lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--log-level", opt.log_level, "trace, debug, info, warn, error, off");
  app.add_option(
         "--rt-priority", opt.rt_priority,
         "SCHED_FIFO priority 1..99 for every thread (realtime runs on a loaded host; 0: off)")
      ->check(CLI::Range(0, 99));
  app.add_option("--nice", opt.nice,
                 "nice value -20..19 for every thread (19: a service off the control path "
                 "yields its core to the others)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--workers", opt.workers,
                 "NMPC workers of the run: 1, or 2 with a standby (gustguard-nmpc --standby)")
      ->check(CLI::Range(1, 2));
  app.add_flag("--lock-memory", opt.lock_memory,
               "mlockall: no page faults mid-run (implied by --rt-priority)");
  app.add_flag("--check-config", check_only,
               "check the options, the scenario and the QoS profile this service would use, "
               "then exit (0: it would run, 2: it would refuse; no DDS entity is made)");
}

std::optional<int> parse_command_line(const std::string& name, CLI::App& app, int argc, char** argv,
                                      ServiceOptions& opt) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(opt.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + name + "] [%^%l%$] %v");
  opt.clock = parse_clock(opt.clock_name);
  return std::nullopt;
}

void add_waitset_flag(CLI::App& app, bool& waitset, const std::string& drains,
                      const std::string& threads) {
  app.add_flag("--waitset", waitset,
               drains +
                   " on the service's thread, woken by a waitset, instead of inline on Fast "
                   "DDS's receive " +
                   threads + " (for comparison)");
}

}  // namespace gustguard::dds
