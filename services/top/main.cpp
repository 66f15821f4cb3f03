// gustguard-top: a look inside a running system, like `ros2 topic hz` or PX4's `uorb top`: every
// topic with its rate, last sample age and newest seq, and each service's status. Best-effort
// readers only, so it never slows a writer down.
#include "gustguard/dds/run/service_main.hpp"
#include "top_monitor.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-top: live topics and service status"};
  gustguard::dds::ServiceOptions opt;
  gustguard::TopMonitor::Options to;
  app.add_option("--interval", to.interval_s, "[s] between two tables");
  app.add_option("--count", to.count, "tables to print, then exit (0: until SIGINT)");
  return gustguard::dds::service_main(
      "top", argc, argv, app, opt,
      [&](auto& o) {
        gustguard::TopMonitor top(o, to);
        return top.run();
      },
      /*need_scenario=*/false);
}
