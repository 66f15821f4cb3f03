#pragma once
// gustguard-bridge: the run's topics over the Foxglove WebSocket protocol (foxglove_server.hpp),
// one channel per topic and per service status, JSON with a JSON Schema (topic_json.hpp). Like
// gustguard-top it is an observer with best-effort readers (profile gg.monitor), drained on its
// own thread, so no writer of the control loop ever waits for it; with a run key
// (GUSTGUARD_RUN_KEY) it forwards only samples whose writer's participant proved a role of the
// run, and counts the others.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "foxglove_server.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"

namespace gustguard::view {

struct BridgeAccess;

class Bridge {
 public:
  struct Options {
    std::string address = "127.0.0.1";
    int port = 8765;  // Foxglove's default; 0: any free port (printed)
    // "R" (every channel) or "TOPIC=R" (that one, over an "R"): at most R [Hz] messages per
    // channel, by wall clock; a run's last sample (end-of-run flag) always goes through. Empty:
    // every sample.
    std::vector<std::string> max_rate_hz;
    std::size_t queue = 4096;  // [messages] per client
    std::string web_root;      // empty: share/gustguard/web beside the executable
    double stats_interval_s = 10.0;
  };
  Bridge(const dds::ServiceOptions& opt, const Options& bo);
  ~Bridge();
  int run();

  struct Tap;

 private:
  friend struct BridgeAccess;
  bool pass_rate(std::uint32_t channel, bool last);

  dds::ServiceOptions opt_;
  Options bo_;
  dds::Node node_;
  std::unique_ptr<FoxgloveServer> server_;
  std::vector<std::unique_ptr<Tap>> taps_;
  dds::StatusBoard board_;
  std::map<std::string, std::uint32_t> status_channel_;  // service -> channel id
  std::vector<double> min_interval_s_;                   // per channel id, 0: none
  std::vector<std::chrono::steady_clock::time_point> last_sent_;
  std::uint64_t decimated_ = 0;
};

// The directory of the page's static files: `given`, else <exe dir>/../share/gustguard/web.
std::string web_root(const std::string& given);

}  // namespace gustguard::view
