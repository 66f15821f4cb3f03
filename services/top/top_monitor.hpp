#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"

namespace gustguard {

class TopMonitor {
 public:
  struct Options {
    double interval_s = 1.0;
    int count = 0;
  };
  TopMonitor(const dds::ServiceOptions& opt, const Options& to);
  ~TopMonitor();
  int run();

  struct TopicStats {
    std::string name;
    std::uint64_t total = 0, window = 0;
    std::uint64_t last_publish_ns = 0;
    long long last_seq = -1;
    int writers = 0;
  };
  struct Tap;

 private:
  void print(double window_s);

  Options to_;
  dds::Node node_;
  std::vector<std::unique_ptr<Tap>> taps_;
  dds::StatusBoard board_;
};

}  // namespace gustguard
