// The field tables generated from the IDL (cmake/idl_fields.py) against the IDL as fastddsgen
// reads it, and against the logger's columns.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "gustguard/dds/io/fields.hpp"
#include "gustguard_topicsPubSubTypes.h"

namespace msg = gustguard::msg;
namespace fields = gustguard::dds::fields;
using fields::Value;

namespace {

// A value for column i that no other column of the sample has.
Value distinct(const fields::Column& c, std::size_t i) {
  switch (c.prim) {
    case fields::Prim::kBool:
      return static_cast<std::int64_t>(i % 2);
    case fields::Prim::kChar:
    case fields::Prim::kOctet:
      return static_cast<std::int64_t>('a' + i % 26);
    case fields::Prim::kInt16:
    case fields::Prim::kUInt16:
    case fields::Prim::kInt32:
    case fields::Prim::kUInt32:
      return static_cast<std::int64_t>(1000 + i);
    case fields::Prim::kInt64:
    case fields::Prim::kUInt64:
      return static_cast<std::int64_t>(1000000000000LL + static_cast<long long>(i));
    case fields::Prim::kFloat:
    case fields::Prim::kDouble:
      return static_cast<double>(i) + 0.25;
    case fields::Prim::kChars:
      return std::string("c").append(std::to_string(i));
  }
  return std::int64_t{0};
}

// Serializes `values` column by column as the table says (CDR, with its alignment), the way a
// writer of this IDL would.
template <class Msg>
std::vector<char> serialize_by_table(const std::vector<Value>& values) {
  constexpr auto& cols = fields::Info<Msg>::kColumns;
  std::vector<char> buf(fields::Info<Msg>::kMaxCdrSize + 64, 0);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const Value& v = values[i];
    switch (cols[i].prim) {
      case fields::Prim::kBool:
        cdr.serialize(std::get<std::int64_t>(v) != 0);
        break;
      case fields::Prim::kChar:
        cdr.serialize(static_cast<char>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kOctet:
        cdr.serialize(static_cast<uint8_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kInt16:
        cdr.serialize(static_cast<int16_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kUInt16:
        cdr.serialize(static_cast<uint16_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kInt32:
        cdr.serialize(static_cast<int32_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kUInt32:
        cdr.serialize(static_cast<uint32_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kInt64:
        cdr.serialize(static_cast<int64_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kUInt64:
        cdr.serialize(static_cast<uint64_t>(std::get<std::int64_t>(v)));
        break;
      case fields::Prim::kFloat:
        cdr.serialize(static_cast<float>(std::get<double>(v)));
        break;
      case fields::Prim::kDouble:
        cdr.serialize(std::get<double>(v));
        break;
      case fields::Prim::kChars: {
        std::vector<char> chars(cols[i].count, '\0');
        const std::string& s = std::get<std::string>(v);
        std::memcpy(chars.data(), s.data(), std::min(s.size(), chars.size()));
        cdr.serializeArray(chars.data(), chars.size());
        break;
      }
    }
  }
  buf.resize(cdr.getSerializedDataLength());
  return buf;
}

// fastddsgen's code serializes m to `bytes`.
template <class PubSub, class Msg>
void expect_serializes_to(Msg& m, std::vector<char> bytes) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t out(type.m_typeSize);
  std::memset(out.data, 0, out.max_size);
  ASSERT_TRUE(type.serialize(&m, &out));
  ASSERT_EQ(out.length, bytes.size());
  std::vector<char> back(out.data, out.data + out.length);
  bytes[0] = back[0];  // the encapsulation's endianness is the host's
  bytes[1] = back[1];
  EXPECT_EQ(back, bytes);
}

std::vector<std::string> golden(const std::string& type) {
  std::ifstream in(std::string(GUSTGUARD_SOURCE_DIR) + "/tests/unit/dds/columns.golden");
  EXPECT_TRUE(in.good()) << "tests/unit/dds/columns.golden";
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string t, name, kind;
    ls >> t >> name >> kind;
    if (t == type) out.push_back(name + " " + kind);
  }
  return out;
}

}  // namespace

// The table, walked over the bytes, reads what fastddsgen's code wrote and writes what it reads:
// same columns, order, primitive types and array sizes. A column the generator left out, added,
// moved or typed wrong shifts every value after it, or the length.
template <class Msg, class PubSub>
void table_walks_the_serialized_sample() {
  constexpr auto& cols = fields::Info<Msg>::kColumns;
  EXPECT_EQ(fields::Info<Msg>::kMaxCdrSize, Msg::getMaxCdrSerializedSize());

  std::vector<Value> values;
  for (std::size_t i = 0; i < cols.size(); ++i) values.push_back(distinct(cols[i], i));
  const std::vector<char> bytes = serialize_by_table<Msg>(values);

  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  Msg m;
  ASSERT_TRUE(type.deserialize(&payload, &m));
  EXPECT_EQ(Msg::getCdrSerializedSize(m) + 4, bytes.size())
      << "the table's columns fill a different length than the IDL's type";

  std::vector<std::string> names;
  std::size_t i = 0;
  fields::visit(m, [&](const std::string& name, auto v) {
    ASSERT_LT(i, cols.size());
    EXPECT_EQ(name, cols[i].name);
    EXPECT_EQ(Value(v), values[i]) << "column " << i << " (" << name << ")";
    names.push_back(name);
    ++i;
  });
  EXPECT_EQ(i, cols.size());

  // And back: the sample fastddsgen's code serializes is the same bytes.
  expect_serializes_to<PubSub>(m, bytes);
}

// The columns and their SQLite types are the logger's schema: they stay as they were.
template <class Msg>
void columns_are_the_loggers_schema() {
  std::vector<std::string> got;
  fields::visit(Msg{}, [&](const std::string& name, auto v) {
    using T = decltype(v);
    const char* kind = std::is_same_v<T, double>        ? "REAL"
                       : std::is_same_v<T, std::string> ? "TEXT"
                                                        : "INTEGER";
    static_assert(std::is_same_v<T, double> || std::is_same_v<T, std::string> ||
                  std::is_same_v<T, std::int64_t>);
    got.push_back(name + " " + kind);
  });
  EXPECT_EQ(got, golden(std::string(fields::Info<Msg>::kName)));
}

// visit_mut() reaches the same fields under the same names: a sample read back column by column
// (as a restarted logger does from its rows) is the sample.
template <class Msg, class PubSub>
void visit_mut_assigns_every_column_back() {
  constexpr auto& cols = fields::Info<Msg>::kColumns;
  std::vector<Value> values;
  for (std::size_t i = 0; i < cols.size(); ++i) values.push_back(distinct(cols[i], i));
  Msg m;
  std::size_t i = 0;
  fields::visit_mut(m, [&](const std::string& name, auto& field) {
    ASSERT_LT(i, cols.size());
    EXPECT_EQ(name, cols[i].name);
    EXPECT_TRUE(fields::assign(field, values[i])) << name;
    ++i;
  });
  EXPECT_EQ(i, cols.size());
  // Serialized, it is the sample the table describes.
  expect_serializes_to<PubSub>(m, serialize_by_table<Msg>(values));
}

// Three tests per topic type: unit.FieldsTable.<Type>, unit.FieldsSchema.<Type>,
// unit.FieldsVisitMut.<Type>.
#define GG_FIELDS_TESTS(T)                                                                  \
  TEST(FieldsTable, T) { table_walks_the_serialized_sample<msg::T, msg::T##PubSubType>(); } \
  TEST(FieldsSchema, T) { columns_are_the_loggers_schema<msg::T>(); }                       \
  TEST(FieldsVisitMut, T) { visit_mut_assigns_every_column_back<msg::T, msg::T##PubSubType>(); }
GG_FIELDS_TESTS(Header)
GG_FIELDS_TESTS(State)
GG_FIELDS_TESTS(Truth)
GG_FIELDS_TESTS(Plan)
GG_FIELDS_TESTS(Command)
GG_FIELDS_TESTS(Residue)
GG_FIELDS_TESTS(Bound)
GG_FIELDS_TESTS(Estimate)
GG_FIELDS_TESTS(GustReport)
GG_FIELDS_TESTS(ServiceHealth)
GG_FIELDS_TESTS(PlantStatus)
GG_FIELDS_TESTS(IndiStatus)
GG_FIELDS_TESTS(NmpcStatus)
GG_FIELDS_TESTS(BoundStatus)
GG_FIELDS_TESTS(GustSensorStatus)
GG_FIELDS_TESTS(LoggerStatus)

TEST(FieldsCheck, AssignConvertsNumbersAndCutsStrings) {
  std::uint16_t u = 0;
  EXPECT_TRUE(fields::assign(u, Value(std::int64_t{7})));
  EXPECT_EQ(u, 7);
  double d = 0.0;
  EXPECT_TRUE(fields::assign(d, Value(2.5)));
  EXPECT_EQ(d, 2.5);
  bool b = false;
  EXPECT_TRUE(fields::assign(b, Value(std::int64_t{1})));
  EXPECT_TRUE(b);
  EXPECT_FALSE(fields::assign(d, Value(std::string("x"))));
  EXPECT_EQ(d, 2.5);
  std::array<char, 4> c{};
  EXPECT_TRUE(fields::assign(c, Value(std::string("hostname"))));
  EXPECT_EQ(std::string(c.data(), 4), "host");
  EXPECT_TRUE(fields::assign(c, Value(std::string("a"))));
  EXPECT_EQ(fields::chars(c), "a");
  EXPECT_FALSE(fields::assign(c, Value(std::int64_t{1})));
}

TEST(FieldsCheck, MembersAreComparesNamesAndOrder) {
  static_assert(fields::members_are<msg::Bound>({"hdr", "wbar", "window_fill"}));
  static_assert(!fields::members_are<msg::Bound>({"hdr", "window_fill", "wbar"}));
  static_assert(!fields::members_are<msg::Bound>({"hdr", "wbar"}));
  static_assert(!fields::members_are<msg::Bound>({"hdr", "wbar", "window_fill", "extra"}));
  static_assert(fields::extent<decltype(msg::Plan().x())> == msg::kMaxHorizon + 1);
  SUCCEED();
}
