#include "gustguard/dds/run/service_main.hpp"

#include <spdlog/spdlog.h>

#include <exception>
#include <thread>

#include "gustguard/config/reader.hpp"
#include "gustguard/dds/run/realtime.hpp"
#include "gustguard/dds/run/startup_checks.hpp"

namespace gustguard::dds {

int service_main(const std::string& name, int argc, char** argv, CLI::App& app, ServiceOptions& opt,
                 const std::function<int(ServiceOptions&)>& run, bool need_scenario) {
  bool check_only = false;
  add_service_options(app, opt, need_scenario, check_only);
  if (const std::optional<int> rc = parse_command_line(name, app, argc, argv, opt)) return *rc;
  if (!opt.scenario_path.empty()) {
    if (const int rc = load_service_scenario(name, opt); rc != 0) return rc;
  }
  if (const int rc = check_run_key(name); rc != 0) return rc;
  if (check_only) return check_participant_profile(name);

  apply_realtime_settings(opt);
  std::thread signals = start_signal_thread();

  int rc = 0;
  try {
    rc = run(opt);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    rc = 1;
  }
  set_stop_handler({});
  stop_signal_thread(signals);
  teardown_ends();
  return rc;
}

}  // namespace gustguard::dds
