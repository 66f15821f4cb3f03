#include "gustguard/dds/run/consumer_loop.hpp"

#include <spdlog/spdlog.h>

namespace gustguard::dds {

void run_consumer(Node& node, StatusBoard& board, bool closed_loop, const ConsumerLoop& c) {
  node.publish_status();
  bool ready = false;
  std::uint64_t last_taken = 0;
  auto last_input = std::chrono::steady_clock::now();
  while (node.wait(std::chrono::milliseconds(100))) {
    c.take_inputs();
    board.poll();
    if (!ready && (!closed_loop || c.outputs_matched())) {
      ready = true;
      node.set_state(ServiceState::kReady);
    }
    if (ready && node.health().state == ServiceState::kReady &&
        board.at_least("plant", ServiceState::kRunning)) {
      node.set_state(ServiceState::kRunning);
    }
    if (c.step()) break;
    const auto plant = board.latest("plant");
    if (plant && plant->service_state() == static_cast<uint16_t>(ServiceState::kFailed)) {
      spdlog::warn("the plant failed: stopping");
      break;
    }
    if (!closed_loop && board.at_least("plant", ServiceState::kFinished)) break;
    if ((c.pending && c.pending()) || c.inputs_taken() != last_taken) {
      last_taken = c.inputs_taken();
      last_input = std::chrono::steady_clock::now();
    } else if (board.at_least("plant", ServiceState::kFinished) &&
               std::chrono::steady_clock::now() - last_input > c.end_grace) {
      spdlog::warn("{}: stopping", c.end_missing_message);
      if (c.on_end_missing) c.on_end_missing();
      break;
    }
  }
}

}  // namespace gustguard::dds
