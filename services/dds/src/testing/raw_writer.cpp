#include "gustguard/dds/testing/raw_writer.hpp"

#include <cstring>
#include <stdexcept>

namespace gustguard::dds {

namespace {
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;

// What RawType writes: the bytes as they are.
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

class RawType final : public fdds::TopicDataType {
 public:
  RawType(const std::string& name, std::uint32_t max_bytes) {
    setName(name.c_str());
    m_typeSize = max_bytes;
    m_isGetKeyDefined = false;
    // No type object: the readers match by type name, as they match the generated types.
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& b = static_cast<RawSample*>(data)->bytes;
    if (b.size() > payload->max_size) return false;
    if (!b.empty()) std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<std::uint32_t>(b.size());
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto& b = static_cast<RawSample*>(data)->bytes;
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, InstanceHandle_t*, bool) override { return false; }
};
}  // namespace

RawWriter::RawWriter(Participant& p, const std::string& topic_name, const std::string& type_name,
                     const std::string& profile, std::uint32_t max_bytes) {
  const fdds::TypeSupport known = p.get()->find_type(type_name);
  if (!known.empty() && dynamic_cast<RawType*>(known.get()) == nullptr) {
    throw std::logic_error("RawWriter on " + topic_name + ": the participant has registered " +
                           type_name + " already; give the raw writer a participant of its own");
  }
  fdds::DataWriterQos q = p.writer_qos(profile);
  // Everything written reaches a reliable reader, also one that matches this writer a little
  // after the writer matched it (a keep-last-1 status profile would have replaced the sample).
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  fdds::Topic* t = p.topic(topic_name, fdds::TypeSupport(new RawType(type_name, max_bytes)));
  publisher_ = p.publisher();
  writer_ = publisher_->create_datawriter(t, q);
  if (writer_ == nullptr) throw std::runtime_error("cannot create a raw writer on " + topic_name);
}

RawWriter::~RawWriter() {
  if (writer_ != nullptr) {
    size_t removed = 0;
    writer_->clear_history(&removed);  // as Writer's destructor (node.hpp)
  }
}

bool RawWriter::write(const std::vector<std::uint8_t>& payload) {
  RawSample s{payload};
  return writer_->write(&s);
}

int RawWriter::matched() const {
  fdds::PublicationMatchedStatus s;
  writer_->get_publication_matched_status(s);
  return s.current_count;
}

bool RawWriter::wait_acked(std::chrono::milliseconds timeout) {
  const Duration d(static_cast<int32_t>(timeout.count() / 1000),
                   static_cast<uint32_t>((timeout.count() % 1000) * 1000000));
  return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

}  // namespace gustguard::dds
