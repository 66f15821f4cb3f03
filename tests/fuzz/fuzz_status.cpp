// libFuzzer target over the status types: the first byte picks PlantStatus, IndiStatus,
// NmpcStatus, BoundStatus, GustSensorStatus or LoggerStatus (modulo 6), the rest is the serialized
// payload, taken through the guarded decode, the field table the logger stores and gustguard-top
// prints, and the status check the StatusBoard applies.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "fuzz_support.hpp"
#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/fields.hpp"
#include "gustguard/dds/participant/guarded_type.hpp"
#include "gustguard_topicsPubSubTypes.h"

namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;

namespace {

volatile double g_sink;

template <class PubSub, class Msg>
void take(eprosima::fastrtps::rtps::SerializedPayload_t* payload) {
  static ggdds::GuardedType<PubSub, Msg> type;
  Msg m;
  if (!type.deserialize(payload, &m)) return;
  ggdds::fields::visit(m, [](const std::string& name, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
      g_sink = static_cast<double>(v.size() + name.size());
    } else {
      g_sink = static_cast<double>(v);
    }
  });
  g_sink = ggdds::check(m.health()).empty() ? 1.0 : 0.0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gg_fuzz::init();
  if (size < 1) return 0;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size - 1));
  if (size > 1) std::memcpy(payload.data, data + 1, size - 1);
  payload.length = static_cast<std::uint32_t>(size - 1);
  switch (data[0] % 6) {
    case 0:
      take<msg::PlantStatusPubSubType, msg::PlantStatus>(&payload);
      break;
    case 1:
      take<msg::IndiStatusPubSubType, msg::IndiStatus>(&payload);
      break;
    case 2:
      take<msg::NmpcStatusPubSubType, msg::NmpcStatus>(&payload);
      break;
    case 3:
      take<msg::BoundStatusPubSubType, msg::BoundStatus>(&payload);
      break;
    case 4:
      take<msg::GustSensorStatusPubSubType, msg::GustSensorStatus>(&payload);
      break;
    default:
      take<msg::LoggerStatusPubSubType, msg::LoggerStatus>(&payload);
      break;
  }
  return 0;
}
