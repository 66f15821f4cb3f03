#include "gustguard/dds/admission/admission.hpp"

#include <fmt/format.h>

namespace gustguard::dds {

bool admit_tick(Rejections& rej, const std::string& topic, long long seq, scheme::TickGate& ticks,
                long t, long now, const char* unit) {
  const auto v = ticks.offer(t, now);
  if (v == scheme::TickGate::Verdict::kAccepted) return true;
  rej.accept(topic, seq, fmt::format("{} {}: {}", unit, t, scheme::to_string(v)));
  return false;
}

}  // namespace gustguard::dds
