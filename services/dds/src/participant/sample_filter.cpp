#include "gustguard/dds/participant/sample_filter.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <cstdlib>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <stdexcept>

#include "gustguard_topics.h"

namespace gustguard::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool every_nth_passes(long long seq, unsigned long flags, long n) {
  return (n > 0 && seq % n == 0) || (flags & msg::kFlagEndOfRun) != 0;
}

namespace {

// Reads only the Header at the start of the sample (CDR, after the 4-byte encapsulation): the
// filter runs once per sample and matched reader on the writer's thread.
class EveryNth final : public fdds::IContentFilter {
 public:
  explicit EveryNth(long n) : n_(n) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    try {
      eprosima::fastcdr::FastBuffer buf(reinterpret_cast<char*>(payload.data), payload.length);
      eprosima::fastcdr::Cdr cdr(buf, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                 eprosima::fastcdr::Cdr::DDS_CDR);
      cdr.read_encapsulation();
      msg::Header h;
      h.deserialize(cdr);
      return every_nth_passes(h.seq(), h.flags(), n_);
    } catch (...) {
      return true;  // undecodable: let the reader's own checks reject and count it
    }
  }
  long n() const { return n_; }

 private:
  long n_;
};

class Factory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* /*filter_class_name*/, const char* /*type_name*/,
                                     const fdds::TopicDataType* /*data_type*/,
                                     const char* /*filter_expression*/, const ParameterSeq& params,
                                     fdds::IContentFilter*& instance) override {
    if (params.length() != 1 || params[0] == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    char* end = nullptr;
    const long n = std::strtol(params[0], &end, 10);
    if (end == params[0] || *end != '\0' || n < 1) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    delete static_cast<EveryNth*>(instance);  // an update replaces the previous instance
    instance = new EveryNth(n);
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char* /*filter_class_name*/,
                                     fdds::IContentFilter* instance) override {
    delete static_cast<EveryNth*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

}  // namespace

fdds::IContentFilterFactory& sample_filter_factory() {
  static Factory f;  // outlives every participant (deleted before exit)
  return f;
}

void register_sample_filters(fdds::DomainParticipant* p) {
  if (p->lookup_content_filter_factory(kEveryNthFilter) != nullptr) return;
  if (p->register_content_filter_factory(kEveryNthFilter, &sample_filter_factory()) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(std::string("cannot register content filter ") + kEveryNthFilter);
}

fdds::ContentFilteredTopic* every_nth_topic(fdds::DomainParticipant* p, fdds::Topic* related,
                                            long n) {
  const std::string name = related->get_name() + "/every" + std::to_string(n);
  if (auto* d = p->lookup_topicdescription(name)) {
    auto* cft = dynamic_cast<fdds::ContentFilteredTopic*>(d);
    if (cft == nullptr) throw std::runtime_error("topic " + name + " is not content-filtered");
    return cft;
  }
  register_sample_filters(p);
  auto* cft = p->create_contentfilteredtopic(name, related, "seq % %0 = 0 or end of run",
                                             {std::to_string(n)}, kEveryNthFilter);
  if (cft == nullptr) throw std::runtime_error("cannot create the filtered topic " + name);
  return cft;
}

}  // namespace gustguard::dds
