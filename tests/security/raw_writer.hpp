#pragma once
// A writer that sends bytes as they are, under the type name of one of the topic types: what a
// participant that does not run gustguard's code could put on a topic (a bool byte of 2, a
// payload cut short or padded). Its readers match it by type name and get the bytes unchanged;
// a reader of the same type takes any payload without decoding it (RawReader).
// Below them, the Slot: one of the rogue's writers, which may be refused (no permission), with
// what it did. Used by gustguard-rogue (tests/security/rogue.cpp).
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gustguard/dds/run/node.hpp"

namespace gustguard::rogue {

using Bytes = std::vector<std::uint8_t>;

// The topic data type: a Bytes object is its sample, serialized as is (encapsulation included).
class RawType : public eprosima::fastdds::dds::TopicDataType {
 public:
  static constexpr std::uint32_t kMaxBytes = 60000;  // [B] below a UDP datagram: no fragments
  explicit RawType(const std::string& type_name) {
    setName(type_name.c_str());
    m_typeSize = kMaxBytes;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* b = static_cast<const Bytes*>(data);
    if (b->size() > payload->max_size) return false;
    std::memcpy(payload->data, b->data(), b->size());
    payload->length = static_cast<std::uint32_t>(b->size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<Bytes*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<std::uint32_t>(static_cast<const Bytes*>(data)->size());
    return [n] { return n; };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

// The serialized payload of a generated sample (the bytes its own writer would send).
template <class PubSub, class Msg>
Bytes serialized(const Msg& m) {
  PubSub t;
  eprosima::fastrtps::rtps::SerializedPayload_t p(t.m_typeSize);
  Msg copy = m;
  if (!t.serialize(&copy, &p)) return {};
  return Bytes(p.data, p.data + p.length);
}

// The Header at the front of a data sample's payload, if the payload holds one.
inline std::optional<msg::Header> header_of(const Bytes& b) {
  if (b.size() < 4) return std::nullopt;
  try {
    eprosima::fastcdr::FastBuffer fb(reinterpret_cast<char*>(const_cast<std::uint8_t*>(b.data())),
                                     b.size());
    eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    msg::Header h;
    h.deserialize(cdr);
    return h;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// A DataWriter of any type (a generated one, or RawType) that counts the readers it matched
// outside the participants `own`: a rogue's own readers match its writers too.
class CountingWriter : public eprosima::fastdds::dds::DataWriterListener {
 public:
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;
  CountingWriter(dds::Participant& p, const std::string& topic_name,
                 eprosima::fastdds::dds::TypeSupport type, const std::string& profile,
                 std::vector<Prefix> own)
      : own_(std::move(own)) {
    // The listener from the start: no match happens before it is in place.
    writer_ =
        p.publisher()->create_datawriter(p.topic(topic_name, type), p.writer_qos(profile), this,
                                         eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw std::runtime_error("cannot create a writer on " + topic_name);
  }
  ~CountingWriter() override {
    size_t removed = 0;
    writer_->set_listener(nullptr);
    writer_->clear_history(&removed);
  }
  CountingWriter(const CountingWriter&) = delete;
  CountingWriter& operator=(const CountingWriter&) = delete;
  bool write(void* sample) { return writer_->write(sample); }
  // Readers of other participants matched so far (a reader that left and came back counts twice).
  int foreign_matched() const { return foreign_.load(); }
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    if (s.current_count_change <= 0) return;
    const auto g = eprosima::fastrtps::rtps::iHandle2GUID(s.last_subscription_handle);
    for (const auto& o : own_)
      if (g.guidPrefix == o) return;
    ++foreign_;
  }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }

 private:
  std::vector<Prefix> own_;
  std::atomic<int> foreign_{0};
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

// A DataReader of RawType: every sample's payload as it came, never decoded.
class RawReader {
 public:
  RawReader(dds::Participant& p, const std::string& topic_name, const std::string& type_name,
            const std::string& profile) {
    reader_ = p.subscriber()->create_datareader(
        p.topic(topic_name, eprosima::fastdds::dds::TypeSupport(new RawType(type_name))),
        p.reader_qos(profile));
    if (reader_ == nullptr) throw std::runtime_error("cannot create a raw reader on " + topic_name);
  }
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  // The next sample with data; false when none is left.
  bool take(Bytes& out, eprosima::fastdds::dds::SampleInfo& info) {
    while (reader_->take_next_sample(&out, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

 private:
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

// A writer that may be refused (no permission): created or not, matched readers, samples out.
struct Outcome {
  bool created = false;
  std::string error;
  int matched_max = 0;
  std::uint64_t written = 0, write_failed = 0;
};

template <class W>
struct Slot {
  std::unique_ptr<W> w;
  Outcome o;
  template <class M>
  void write_any(M& m) {
    if (!w) return;
    if (w->write(&m))
      ++o.written;
    else
      ++o.write_failed;
  }
  void poll_matched() {
    if (w) o.matched_max = std::max(o.matched_max, w->foreign_matched());
  }
};

template <class W, class... A>
void make(Slot<W>& slot, A&&... args) {
  try {
    slot.w = std::make_unique<W>(std::forward<A>(args)...);
    slot.o.created = true;
  } catch (const std::exception& e) {
    slot.o.error = e.what();
    spdlog::warn("{}", e.what());
  }
}

template <class PubSub>
eprosima::fastdds::dds::TypeSupport typed() {
  return eprosima::fastdds::dds::TypeSupport(new PubSub());
}
inline eprosima::fastdds::dds::TypeSupport raw(const eprosima::fastdds::dds::TopicDataType& of) {
  return eprosima::fastdds::dds::TypeSupport(new RawType(of.getName()));
}

inline nlohmann::json to_json(const Outcome& o) {
  nlohmann::json j = {{"created", o.created},
                      {"matched_max", o.matched_max},
                      {"written", o.written},
                      {"write_failed", o.write_failed}};
  if (!o.error.empty()) j["error"] = o.error;
  return j;
}

}  // namespace gustguard::rogue
