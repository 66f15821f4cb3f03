#pragma once
// The command line every service shares: --scenario, --domain, --clock, --log-level and the
// realtime settings (realtime.hpp), parsed into ServiceOptions; logging set up from it.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "gustguard/dds/participant/participant.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::dds {

struct ServiceOptions {
  std::string scenario_path;
  int domain = 0;
  std::string clock_name = "lockstep";
  std::string log_level = "info";
  int rt_priority = 0;       // SCHED_FIFO priority of every thread of the service (0: normal)
  bool lock_memory = false;  // mlockall (implied by rt_priority)
  int nice = 0;              // nice value of every thread (launch.sh: 19 for the logger)
  int workers = 1;           // NMPC workers of the run: 2 with a standby (launch.sh --standby)
  Clock clock = Clock::kLockstep;
  scenario::Scenario scenario;
};

// Adds the common options to `app` (the caller may add its own first); `need_scenario` false makes
// --scenario optional (tools). --check-config sets `check_only`.
void add_service_options(CLI::App& app, ServiceOptions& opt, bool need_scenario, bool& check_only);

// Parses argv into `opt`, then sets the log level and the log lines' pattern (naming the service
// `name`) and opt.clock. Returns the exit code when the command line ends the program (0 after
// --help, 2 for an option refused), nothing when the service goes on.
std::optional<int> parse_command_line(const std::string& name, CLI::App& app, int argc, char** argv,
                                      ServiceOptions& opt);

// --waitset (indi, the worker, the bound monitor, the gust sensor): `drains` (what the service then
// does on its own thread, "drain the state reader") woken by a waitset, instead of inline on Fast
// DDS's receive `threads` (Reader::on_data), for comparison.
void add_waitset_flag(CLI::App& app, bool& waitset, const std::string& drains,
                      const std::string& threads = "thread");

}  // namespace gustguard::dds
