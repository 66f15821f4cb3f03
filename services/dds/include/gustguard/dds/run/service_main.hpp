#pragma once
// The skeleton every service's main() shares: the common options (--scenario, --domain, --clock,
// --log-level), the scenario loaded and validated before any DDS entity exists, SIGINT/SIGTERM
// turned into a stop request on a thread of their own, and exit codes (0 done or stopped, 1
// runtime failure, 2 configuration error).
#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <string>

#include "gustguard/dds/run/node.hpp"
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

// The service's work is done with exit code `rc`; what follows is the deletion of its DDS entities.
// If that takes longer than kTeardownLimit, the process logs it and exits with `rc` at once:
// Fast DDS 2.9 was seen to hang for more than 30 s deleting a writer after all its readers
// stopped at the same moment (architecture.md, "Tests"). Every service's main() calls it through
// run_service(svc). With the launcher gone (GUSTGUARD_PARENT_PID) the limit is 500 ms: the
// service must be gone within a second of it.
inline constexpr std::chrono::milliseconds kTeardownLimit{2000};
void teardown_begins(int rc);

// The end of a service's main(): runs it, then arms the teardown watchdog (above)
// for the deletion of its DDS entities, which go with `svc` after this returns.
// The stop handler goes first: it calls into `svc`, which is being deleted from here on (a stop
// request during the teardown, from a signal or the launcher going, otherwise ran on a service
// half gone and held the signal thread, whose launcher watch then could not end the process).
template <class Service>
int run_service(Service& svc);

// Called on the signal thread when SIGINT or SIGTERM arrives (set it to the node's request_stop).
void set_stop_handler(std::function<void()> f);

template <class Service>
int run_service(Service& svc) {
  const int rc = svc.run();
  set_stop_handler({});
  teardown_begins(rc);
  return rc;
}
bool stop_signalled();

// Adds the common options to `app` (the caller may add its own first), parses argv, loads the
// scenario, sets up logging and signals, then calls run(opt), which builds the service's adapter
// and runs it to the end. `need_scenario` false makes --scenario optional (tools).
int service_main(const std::string& name, int argc, char** argv, CLI::App& app, ServiceOptions& opt,
                 const std::function<int(ServiceOptions&)>& run, bool need_scenario = true);

}  // namespace gustguard::dds
