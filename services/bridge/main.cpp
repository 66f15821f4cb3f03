// gustguard-bridge: a run's topics in the browser and in Foxglove, over the Foxglove WebSocket
// protocol, and the page that charts them (docs/viewing.md). Joins a domain as an observer:
//   gustguard-bridge --domain N [--port P] [--address A] [--max-rate-hz R|TOPIC=R ...]
// or started by deploy/launch.sh --view [PORT].
#include "bridge_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-bridge: a run's topics over the Foxglove WebSocket protocol"};
  gustguard::dds::ServiceOptions opt;
  gustguard::view::Bridge::Options bo;
  app.add_option("--address", bo.address, "IPv4 address to listen on (default: loopback only)");
  app.add_option("--port", bo.port, "TCP port (0: any free one, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--max-rate-hz", bo.max_rate_hz,
                 "R or TOPIC=R: at most R [Hz] messages per channel (repeatable)");
  app.add_option("--queue", bo.queue, "[messages] per client before its oldest is dropped")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--web-root", bo.web_root,
                 "the page's directory (default: share/gustguard/web beside bin/)");
  app.add_option("--stats-interval", bo.stats_interval_s, "[s] between two counter logs");
  return gustguard::dds::service_main(
      "bridge", argc, argv, app, opt,
      [&](auto& o) {
        gustguard::view::Bridge bridge(o, bo);
        return gustguard::dds::run_service(bridge);
      },
      /*need_scenario=*/false);
}
