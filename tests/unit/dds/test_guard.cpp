// The guarded TopicDataType: no payload makes deserialize throw; every undecodable one is counted
// by kind, and a well-formed one (with the padding a writer may add) decodes.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "gustguard/dds/participant/guarded_type.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/testing/raw_writer.hpp"
#include "gustguard_topicsPubSubTypes.h"

namespace msg = gustguard::msg;
namespace ggdds = gustguard::dds;
using ggdds::DecodeError;

namespace {
template <class PubSub, class Msg>
bool decode(ggdds::GuardedType<PubSub, Msg>& type, const std::vector<std::uint8_t>& bytes,
            Msg* out) {
  eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(bytes.size() + 1));
  if (!bytes.empty()) std::memcpy(p.data, bytes.data(), bytes.size());
  p.length = static_cast<uint32_t>(bytes.size());
  bool ok = false;
  EXPECT_NO_THROW(ok = type.deserialize(&p, out));
  return ok;
}

msg::Command a_command() {
  msg::Command c;
  ggdds::stamp(c.hdr(), 120, 12, 0.12);
  c.beta_c(0.05);
  c.saturated(true);
  return c;
}
}  // namespace

TEST(Guard, WellFormedSampleDecodes) {
  ggdds::GuardedType<msg::CommandPubSubType, msg::Command> type;
  const auto good = ggdds::serialized<msg::CommandPubSubType>(a_command());
  ASSERT_FALSE(good.empty());
  msg::Command m;
  EXPECT_TRUE(decode(type, good, &m));
  EXPECT_EQ(m.hdr().seq(), 120);
  EXPECT_EQ(m.beta_c(), 0.05);
  EXPECT_TRUE(m.saturated());
  // A writer may pad the payload to a multiple of 4 bytes.
  auto padded = good;
  padded.resize((good.size() + 3) / 4 * 4, 0);
  EXPECT_TRUE(decode(type, padded, &m));
  EXPECT_EQ(type.count(), 0u);
}

TEST(Guard, BadBooleanIsCountedNotThrown) {
  ggdds::GuardedType<msg::CommandPubSubType, msg::Command> type;
  auto bad = ggdds::serialized<msg::CommandPubSubType>(a_command());
  bad.back() = 2;  // nonfinite, the last boolean
  msg::Command m;
  EXPECT_FALSE(decode(type, bad, &m));
  EXPECT_EQ(type.count(DecodeError::kMalformed), 1u);
  EXPECT_EQ(type.kind(), ggdds::TopicKind::kCommand);

  ggdds::GuardedType<msg::ResiduePubSubType, msg::Residue> rtype;
  msg::Residue r;
  ggdds::stamp(r.hdr(), 10, 1, 0.01);
  auto rbad = ggdds::serialized<msg::ResiduePubSubType>(r);
  rbad.back() = 0xff;  // valid
  EXPECT_FALSE(decode(rtype, rbad, &r));
  EXPECT_EQ(rtype.count(DecodeError::kMalformed), 1u);
}

TEST(Guard, EveryTruncationIsCounted) {
  ggdds::GuardedType<msg::PlanPubSubType, msg::Plan> type;
  msg::Plan p;
  ggdds::stamp(p.hdr(), 10, 1, 0.01);
  const auto good = ggdds::serialized<msg::PlanPubSubType>(p);
  msg::Plan m;
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_FALSE(decode(type, std::vector<std::uint8_t>(good.begin(), good.begin() + n), &m)) << n;
  }
  // Shorter than the encapsulation, or than the body: both are truncations.
  EXPECT_EQ(type.count(DecodeError::kTruncated), good.size());
  EXPECT_EQ(type.count(), good.size());
}

TEST(Guard, LongerThanTheTypeIsCounted) {
  ggdds::GuardedType<msg::StatePubSubType, msg::State> type;
  msg::State s;
  ggdds::stamp(s.hdr(), 10, 1, 0.01);
  const auto good = ggdds::serialized<msg::StatePubSubType>(s);
  msg::State m;
  for (std::size_t extra : {4u, 5u, 64u, 100000u}) {
    auto longer = good;
    longer.resize(good.size() + extra, 0);
    EXPECT_FALSE(decode(type, longer, &m)) << extra;
  }
  EXPECT_EQ(type.count(DecodeError::kOversized), 4u);
}

TEST(Guard, BadEncapsulationIsCounted) {
  ggdds::GuardedType<msg::BoundPubSubType, msg::Bound> type;
  msg::Bound b;
  ggdds::stamp(b.hdr(), 10, 1, 0.01);
  auto bad = ggdds::serialized<msg::BoundPubSubType>(b);
  bad[1] = 0x0a;  // not CDR_BE / CDR_LE
  msg::Bound m;
  EXPECT_FALSE(decode(type, bad, &m));
  EXPECT_EQ(type.count(), 1u);
  // Big-endian is CDR as well: it decodes.
  msg::Bound be;
  eprosima::fastrtps::rtps::SerializedPayload_t p(256);
  eprosima::fastcdr::FastBuffer fb(reinterpret_cast<char*>(p.data), p.max_size);
  eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::BIG_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  b.serialize(cdr);
  const std::vector<std::uint8_t> bytes(p.data, p.data + cdr.getSerializedDataLength());
  EXPECT_TRUE(decode(type, bytes, &be));
  EXPECT_EQ(be.hdr().seq(), 10);
  EXPECT_EQ(type.count(), 1u);
}
