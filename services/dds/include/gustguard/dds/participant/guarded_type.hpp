#pragma once
// The TopicDataType every Reader and Writer registers: fastddsgen's PubSubType, with a
// deserialize that no payload can make throw. Fast DDS 2.9 deserializes a sample when a reader
// takes it (DataReaderImpl's ReadTakeCommand, on the thread that calls take: a service's own
// thread, or Fast DDS's receive thread for an inline handler) and drops it, uncounted, when
// deserialize returns false. The generated deserialize catches only Fast CDR's
// NotEnoughMemoryException: a boolean byte other than 0 or 1 (BadParamException) went through
// take_next_sample and ended the service, or aborted it on the receive thread. Here every
// exception is caught, and every sample that cannot be decoded is counted per topic type and
// logged (throttled) before it is dropped.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <string>
#include <type_traits>

#include "gustguard_topics.h"

namespace gustguard::dds {

// The topics a sample can come on, for the per-topic counters (ServiceHealth.undecodable_*).
enum class TopicKind : int {
  kState,
  kTruth,
  kPlan,
  kCommand,
  kResidue,
  kBound,
  kStatus,
  kEstimate,
  kGustReport
};
inline constexpr int kTopicKinds = 9;
const char* to_string(TopicKind k);  // "state", ..., "status"

template <class Msg>
constexpr TopicKind topic_kind() {
  if constexpr (std::is_same_v<Msg, msg::State>) return TopicKind::kState;
  if constexpr (std::is_same_v<Msg, msg::Truth>) return TopicKind::kTruth;
  if constexpr (std::is_same_v<Msg, msg::Plan>) return TopicKind::kPlan;
  if constexpr (std::is_same_v<Msg, msg::Command>) return TopicKind::kCommand;
  if constexpr (std::is_same_v<Msg, msg::Residue>) return TopicKind::kResidue;
  if constexpr (std::is_same_v<Msg, msg::Bound>) return TopicKind::kBound;
  if constexpr (std::is_same_v<Msg, msg::Estimate>) return TopicKind::kEstimate;
  if constexpr (std::is_same_v<Msg, msg::GustReport>) return TopicKind::kGustReport;
  return TopicKind::kStatus;
}

// Why a payload could not be decoded.
enum class DecodeError : int {
  kMalformed,  // Fast CDR refused a value (a boolean byte other than 0 or 1, the encapsulation)
  kTruncated,  // shorter than the type
  kOversized,  // longer than the type (fixed-size types: a well-formed payload has one length)
};

// Counts of one topic type's undecodable samples.
class DecodeCounter {
 public:
  explicit DecodeCounter(TopicKind kind) : kind_(kind) {}
  TopicKind kind() const { return kind_; }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  std::uint64_t count(DecodeError e) const {
    return by_error_[static_cast<int>(e)].load(std::memory_order_relaxed);
  }
  // Counts and logs (the first ten, then one in a thousand).
  void failed(DecodeError e, const char* type_name, std::size_t bytes, const std::string& why);

 private:
  TopicKind kind_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> by_error_[3]{};
};

// Decodes `payload` into `msg` with the generated type; never throws. Returns false, and counts,
// for a payload that is not a well-formed sample of Msg.
template <class PubSub, class Msg>
bool guarded_deserialize(PubSub& type, DecodeCounter& counter,
                         eprosima::fastrtps::rtps::SerializedPayload_t* payload, Msg* msg) {
  // 4 bytes of encapsulation, then the fixed-size CDR body; a writer may pad the payload to a
  // multiple of 4 (RTPS submessage alignment).
  constexpr std::size_t kEncapsulation = 4;
  const std::size_t bytes = payload->length;
  try {
    if (bytes > kEncapsulation + Msg::getMaxCdrSerializedSize() + 3) {
      counter.failed(DecodeError::kOversized, type.getName(), bytes, "longer than the type");
      return false;
    }
    if (!type.PubSub::deserialize(payload, msg)) {
      counter.failed(DecodeError::kTruncated, type.getName(), bytes, "shorter than the type");
      return false;
    }
    const std::size_t used = kEncapsulation + Msg::getCdrSerializedSize(*msg);
    if (bytes > (used + 3) / 4 * 4) {
      counter.failed(DecodeError::kOversized, type.getName(), bytes,
                     "longer than the type (" + std::to_string(used) + " bytes)");
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    counter.failed(DecodeError::kMalformed, type.getName(), bytes, e.what());
  } catch (...) {
    counter.failed(DecodeError::kMalformed, type.getName(), bytes, "unknown exception");
  }
  return false;
}

template <class PubSub, class Msg>
class GuardedType final : public PubSub, public DecodeCounter {
 public:
  GuardedType() : DecodeCounter(topic_kind<Msg>()) {}
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    return guarded_deserialize<PubSub, Msg>(*this, *this, payload, static_cast<Msg*>(data));
  }
};

}  // namespace gustguard::dds
