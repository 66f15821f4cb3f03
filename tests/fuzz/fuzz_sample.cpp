// libFuzzer target over one topic type (GG_FUZZ_TYPE: State, Truth, Plan, Command, Residue,
// Bound, Estimate, GustReport): the input is a sample's serialized payload (encapsulation
// included), taken through all a reader does with it: the guarded decode (guarded_type.hpp), the
// field table as the logger stores it, validation against the headline run's envelope and, when
// valid, the conversion to the library type. State also goes through the NMPC worker's every-n-th
// content filter, which reads the payload on the writer's side.
#include <cstdint>
#include <cstring>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <string>
#include <type_traits>

#include "fuzz_support.hpp"
#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/io/fields.hpp"
#include "gustguard/dds/participant/guarded_type.hpp"
#include "gustguard/dds/participant/sample_filter.hpp"
#include "gustguard_topicsPubSubTypes.h"

namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;

#define GG_CAT2(a, b) a##b
#define GG_CAT(a, b) GG_CAT2(a, b)
using Msg = msg::GG_FUZZ_TYPE;
using PubSub = msg::GG_CAT(GG_FUZZ_TYPE, PubSubType);

namespace {

volatile double g_sink;  // keeps what is computed from being optimised away

template <class V>
void consume(const V& v) {
  if constexpr (std::is_same_v<V, std::string>) {
    g_sink = static_cast<double>(v.size());
  } else {
    g_sink = static_cast<double>(v);
  }
}

// To the library type, as the service that takes the sample does (the logger stores a truth's
// fields as they are).
template <class M>
void convert(const M& m) {
  if constexpr (std::is_same_v<M, msg::State>) g_sink = ggdds::to_state(m)[0];
  if constexpr (std::is_same_v<M, msg::Plan>) g_sink = ggdds::to_plan(m).u_at(3);
  if constexpr (std::is_same_v<M, msg::Command>) g_sink = ggdds::to_command(m).beta_c;
  if constexpr (std::is_same_v<M, msg::Residue>) g_sink = ggdds::to_residue(m).w_res_alpha;
  if constexpr (std::is_same_v<M, msg::Bound>) g_sink = ggdds::to_bound(m).wbar;
  if constexpr (std::is_same_v<M, msg::Estimate>) g_sink = ggdds::to_estimate(m).w_alpha;
  if constexpr (std::is_same_v<M, msg::GustReport>) g_sink = ggdds::to_gust_report(m).gust_mps;
}

[[maybe_unused]] eprosima::fastdds::dds::IContentFilter* every_nth_filter() {
  static eprosima::fastdds::dds::IContentFilter* f = [] {
    eprosima::fastdds::dds::IContentFilter* inst = nullptr;
    eprosima::fastdds::dds::LoanableSequence<const char*> params;
    params.length(1);
    params[0] = "10";
    ggdds::sample_filter_factory().create_content_filter(
        ggdds::kEveryNthFilter, "gustguard::msg::State", nullptr, "", params, inst);
    return inst;
  }();
  return f;
}

}  // namespace

// The envelope once, before the first input: it simulates the wing (about 0.1 s, tens of seconds
// under the sanitizers on a loaded machine), which would count against that input's timeout.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gg_fuzz::init();
  static_cast<void>(gg_fuzz::envelope());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gg_fuzz::init();
  static ggdds::GuardedType<PubSub, Msg> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  if constexpr (std::is_same_v<Msg, msg::State>) {
    eprosima::fastdds::dds::IContentFilter::FilterSampleInfo info;
    g_sink =
        every_nth_filter()->evaluate(payload, info, eprosima::fastrtps::rtps::GUID_t()) ? 1 : 0;
  }
  Msg m;
  if (!type.deserialize(&payload, &m)) return 0;
  ggdds::fields::visit(m, [](const std::string&, const auto& v) { consume(v); });
  if (ggdds::check(m, gg_fuzz::envelope()).empty()) convert(m);
  return 0;
}
