// gustguard-bridge: a run's topics in the browser and in Foxglove, over the Foxglove WebSocket
// protocol, and the page that charts them (docs/viewing.md). Joins a domain as an observer:
//   gustguard-bridge --domain N [--port P] [--address A] [--max-rate-hz R|TOPIC=R ...]
// or started by deploy/launch.sh --view [PORT]; or serves a recorded run (no DDS):
//   gustguard-bridge --replay RUN_DIR [--speed X] [--once] [--port P] [--address A]
#include <string>

#include "bridge_service.hpp"
#include "replay.hpp"
#include "topic_json.hpp"

namespace {
// --max-rate-hz R or TOPIC=R, R > 0: checked while the command line is parsed (exit 2).
std::string check_rate(const std::string& r) {
  const auto eq = r.find('=');
  const std::string topic = eq == std::string::npos ? "" : r.substr(0, eq);
  const std::string hz = eq == std::string::npos ? r : r.substr(eq + 1);
  if (!topic.empty() && gustguard::view::find_topic(topic) == nullptr)
    return "--max-rate-hz " + r + ": no topic '" + topic + "' (gustguard/state, ...)";
  try {
    std::size_t used = 0;
    if (std::stod(hz, &used) > 0 && used == hz.size()) return "";
  } catch (const std::exception&) {
  }
  return "--max-rate-hz " + r + ": expected R or TOPIC=R with R > 0 [Hz]";
}
}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != "--replay" && std::string(argv[i]).rfind("--replay=", 0) != 0)
      continue;
    CLI::App app{"gustguard-bridge --replay: a recorded run over the Foxglove WebSocket protocol"};
    gustguard::view::ReplayOptions ro;
    app.add_option("--replay", ro.run_dir, "RUN_DIR: serves RUN_DIR/log.db")->required();
    app.add_option("--speed", ro.speed, "X times as fast as it was recorded")
        ->check(CLI::PositiveNumber);
    app.add_flag("--once", ro.once, "one replay, then exit (default: again for each new client)");
    app.add_option("--address", ro.address, "IPv4 address to listen on (default: loopback only)")
        ->check(CLI::ValidIPV4);
    app.add_option("--port", ro.port, "TCP port (0: any free one, printed)")
        ->check(CLI::Range(0, 65535));
    app.add_option("--queue", ro.queue, "[messages] per client before its oldest is dropped")
        ->check(CLI::Range(1, 1000000));
    app.add_option("--web-root", ro.web_root,
                   "the page's directory (default: share/gustguard/web beside bin/)");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : 2;
    }
    return gustguard::view::replay(ro);
  }
  CLI::App app{"gustguard-bridge: a run's topics over the Foxglove WebSocket protocol"};
  gustguard::dds::ServiceOptions opt;
  gustguard::view::Bridge::Options bo;
  app.add_option("--address", bo.address, "IPv4 address to listen on (default: loopback only)")
      ->check(CLI::ValidIPV4);
  app.add_option("--port", bo.port, "TCP port (0: any free one, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--max-rate-hz", bo.max_rate_hz,
                 "R or TOPIC=R: at most R [Hz] messages per channel (repeatable)")
      ->check(CLI::Validator(check_rate, "R|TOPIC=R"));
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
