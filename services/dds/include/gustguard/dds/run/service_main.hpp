#pragma once
// The skeleton every service's main() shares, composed of the jobs of its own files: the common
// options (command_line.hpp), the scenario and run key checked before any DDS entity exists
// (startup_checks.hpp), the realtime settings (realtime.hpp), SIGINT/SIGTERM turned into a stop
// request on a thread of their own and the teardown watchdog (signals.hpp), and exit codes (0 done
// or stopped, 1 runtime failure, 2 configuration error).
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "gustguard/dds/run/command_line.hpp"
#include "gustguard/dds/run/signals.hpp"

namespace gustguard::dds {

// The end of a service's main(): runs it, then arms the teardown watchdog (signals.hpp)
// for the deletion of its DDS entities, which go with `svc` after this returns.
// The stop handler goes first: it calls into `svc`, which is being deleted from here on (a stop
// request during the teardown, from a signal or the launcher going, otherwise ran on a service
// half gone and held the signal thread, whose launcher watch then could not end the process).
template <class Service>
int run_service(Service& svc) {
  const int rc = svc.run();
  set_stop_handler({});
  teardown_begins(rc);
  return rc;
}

// Adds the common options to `app` (the caller may add its own first), parses argv, loads the
// scenario, sets up logging and signals, then calls run(opt), which builds the service's adapter
// and runs it to the end. `need_scenario` false makes --scenario optional (tools).
int service_main(const std::string& name, int argc, char** argv, CLI::App& app, ServiceOptions& opt,
                 const std::function<int(ServiceOptions&)>& run, bool need_scenario = true);

// A service's main(): service_main, whose run builds Service(opt, args...) and runs it
// (run_service). `args` are read when the service is built, after the command line is parsed.
template <class Service, class... Args>
int service_main_of(const std::string& name, int argc, char** argv, CLI::App& app,
                    const Args&... args) {
  ServiceOptions opt;
  return service_main(name, argc, argv, app, opt, [&](ServiceOptions& o) {
    Service svc(o, args...);
    return run_service(svc);
  });
}

}  // namespace gustguard::dds
