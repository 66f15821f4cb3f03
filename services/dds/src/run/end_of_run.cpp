#include "gustguard/dds/run/end_of_run.hpp"

#include <spdlog/spdlog.h>

#include <cstdint>
#include <optional>

namespace gustguard::dds {

bool wait_for_readers(Node& node, StatusBoard* board, std::chrono::seconds limit,
                      const std::function<bool(std::chrono::milliseconds slice)>& acked) {
  using std::chrono::milliseconds;
  using std::chrono::steady_clock;
  if (node.stop_requested()) return acked(milliseconds(150));
  const auto t0 = steady_clock::now();
  auto progress_t = t0;
  std::uint64_t logger_in = 0;
  while (!acked(milliseconds(500))) {
    const auto now = steady_clock::now();
    if (board != nullptr) {
      board->poll();
      const std::optional<msg::ServiceHealth> lh = board->latest("logger");
      if (lh && lh->samples_in() > logger_in) {
        logger_in = lh->samples_in();
        progress_t = now;
      }
    }
    if (node.stop_requested() || now - progress_t > kNoProgress || now - t0 > limit) {
      spdlog::warn("not every reader acknowledged the last samples ({:.1f} s waited)",
                   std::chrono::duration<double>(now - t0).count());
      return false;
    }
  }
  const double waited = std::chrono::duration<double>(steady_clock::now() - t0).count();
  if (waited > 1.0)
    spdlog::info("every reader acknowledged the last samples after {:.1f} s", waited);
  return true;
}

}  // namespace gustguard::dds
