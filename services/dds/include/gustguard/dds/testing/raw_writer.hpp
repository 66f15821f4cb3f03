#pragma once
// A writer of arbitrary payload bytes on one of the project's topics, under the topic's type
// name: what no well-behaved writer sends (a boolean byte of 2, a truncated or an oversized
// sample), for the system tests and the rogue-participant tool. It must have a participant of its
// own: a participant registers one TopicDataType per type name, and this one passes bytes
// through.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "gustguard/dds/run/node.hpp"

namespace gustguard::dds {

class RawWriter {
 public:
  // `type_name` as the project's types are registered ("gustguard::msg::Command"); `profile` a
  // data_writer profile (a reliable one reaches every reader), its history made keep-all;
  // payloads up to `max_bytes`.
  RawWriter(Participant& p, const std::string& topic_name, const std::string& type_name,
            const std::string& profile, std::uint32_t max_bytes = 4096);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  // Writes `payload` as the sample's whole serialized payload (encapsulation included).
  bool write(const std::vector<std::uint8_t>& payload);
  int matched() const;
  bool wait_acked(std::chrono::milliseconds timeout);

 private:
  fdds::DataWriter* writer_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
};

// The serialized payload (encapsulation included) of a well-formed sample, to damage.
template <class PubSub, class Msg>
std::vector<std::uint8_t> serialized(const Msg& m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t p(type.m_typeSize);
  if (!type.serialize(const_cast<Msg*>(&m), &p)) return {};
  return std::vector<std::uint8_t>(p.data, p.data + p.length);
}

}  // namespace gustguard::dds
