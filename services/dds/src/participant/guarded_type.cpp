#include "gustguard/dds/participant/guarded_type.hpp"

#include <spdlog/spdlog.h>

namespace gustguard::dds {

const char* to_string(TopicKind k) {
  switch (k) {
    case TopicKind::kState:
      return "state";
    case TopicKind::kTruth:
      return "truth";
    case TopicKind::kPlan:
      return "plan";
    case TopicKind::kCommand:
      return "command";
    case TopicKind::kResidue:
      return "residue";
    case TopicKind::kBound:
      return "bound";
    case TopicKind::kStatus:
      return "status";
    case TopicKind::kEstimate:
      return "estimate";
    case TopicKind::kGustReport:
      return "gust_report";
  }
  return "?";
}

void DecodeCounter::failed(DecodeError e, const char* type_name, std::size_t bytes,
                           const std::string& why) {
  by_error_[static_cast<int>(e)].fetch_add(1, std::memory_order_relaxed);
  const std::uint64_t n = count_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (n <= 10 || n % 1000 == 0) {
    spdlog::warn(
        "dropped an undecodable {} sample on a {} topic: {} ({} bytes; {} undecodable so far)",
        type_name, to_string(kind_), why, bytes, n);
  }
}

}  // namespace gustguard::dds
