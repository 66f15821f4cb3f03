#include "topic_json.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace gustguard::view {

namespace f = dds::fields;

namespace {

template <class Msg>
TopicInfo info(std::string topic, std::string table) {
  return TopicInfo{std::move(topic), std::move(table),
                   "gustguard.msg." + std::string(f::Info<Msg>::kName),
                   Columns(f::Info<Msg>::kColumns)};
}

void append_escaped(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
}

const char* json_type(f::Prim p) {
  switch (p) {
    case f::Prim::kBool:
      return "boolean";
    case f::Prim::kFloat:
    case f::Prim::kDouble:
      return "number";
    case f::Prim::kChars:
      return "string";
    default:
      return "integer";
  }
}

}  // namespace

const std::vector<TopicInfo>& topics() {
  static const std::vector<TopicInfo> t = {
      info<msg::State>("gustguard/state", "state"),
      info<msg::Truth>("gustguard/truth", "truth"),
      info<msg::Plan>("gustguard/plan", "plan"),
      info<msg::Command>("gustguard/command", "command"),
      info<msg::Residue>("gustguard/residue", "residue"),
      info<msg::Bound>("gustguard/bound", "bound"),
      info<msg::Estimate>("gustguard/estimate", "estimate"),
      info<msg::PlantStatus>("gustguard/status/plant", "status_plant"),
      info<msg::IndiStatus>("gustguard/status/indi", "status_indi"),
      info<msg::NmpcStatus>("gustguard/status/nmpc", "status_nmpc"),
      info<msg::BoundStatus>("gustguard/status/bound", "status_bound"),
      info<msg::LoggerStatus>("gustguard/status/logger", "status_logger"),
      info<msg::NmpcStatus>("gustguard/status/standby", "status_standby"),
      info<msg::GustReport>("gustguard/gust_report", "gust_report"),
      info<msg::GustSensorStatus>("gustguard/status/gustsensor", "status_gustsensor"),
  };
  return t;
}

const TopicInfo* find_topic(std::string_view topic) {
  for (const auto& t : topics())
    if (t.topic == topic) return &t;
  return nullptr;
}

const TopicInfo* find_table(std::string_view table) {
  for (const auto& t : topics())
    if (t.table == table) return &t;
  return nullptr;
}

std::string json_schema(const TopicInfo& t) {
  std::string s = R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":)";
  append_escaped(s, t.schema_name);
  s += R"(,"type":"object","properties":{)";
  bool first = true;
  for (const auto& c : t.columns) {
    if (!first) s += ',';
    first = false;
    append_escaped(s, c.name);
    s += R"(:{"type":")";
    s += json_type(c.prim);
    s += "\"}";
  }
  s += "}}";
  return s;
}

std::string encode(Columns columns, const std::vector<f::Value>& values) {
  if (values.size() != columns.size())
    throw std::invalid_argument("encode: " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns.size()) + " columns");
  std::string out;
  out.reserve(24 * values.size() + 2);
  out += '{';
  char buf[40];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ',';
    append_escaped(out, columns[i].name);
    out += ':';
    const auto& v = values[i];
    if (const auto* d = std::get_if<double>(&v)) {
      if (std::isfinite(*d)) {
        std::snprintf(buf, sizeof buf, "%.17g", *d);
        out += buf;
      } else {
        out += "null";
      }
    } else if (const auto* n = std::get_if<std::int64_t>(&v)) {
      if (columns[i].prim == f::Prim::kBool) {
        out += *n != 0 ? "true" : "false";
      } else if (columns[i].prim == f::Prim::kUInt64) {
        // publish_ns and the counters: unsigned in the IDL, carried in an int64 by visit().
        std::snprintf(buf, sizeof buf, "%llu",
                      static_cast<unsigned long long>(static_cast<std::uint64_t>(*n)));
        out += buf;
      } else {
        std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(*n));
        out += buf;
      }
    } else {
      append_escaped(out, std::get<std::string>(v));
    }
  }
  out += '}';
  return out;
}

}  // namespace gustguard::view
