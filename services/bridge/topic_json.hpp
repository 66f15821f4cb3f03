#pragma once
// One sample as JSON, with its JSON Schema: what the bridge sends over the Foxglove WebSocket
// protocol and what gustguard-export writes into MCAP, so that a live run and a recorded one
// carry the same channels, schemas and values. A sample is one flat object keyed by the logger's
// column names (dds::fields: arrays flattened as name_i, plans x_<step>_<state>), the numbers as
// the IDL holds them: integers as integers, booleans as true/false, doubles printed with 17
// significant digits so that a reader gets the same double back (a non-finite double, which
// JSON has no spelling for, is null).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gustguard/dds/io/fields.hpp"

namespace gustguard::view {

using Columns = std::span<const dds::fields::Column>;

// One channel: the DDS topic name (also the Foxglove topic), the log.db table it is recorded in,
// the schema's name and its columns.
struct TopicInfo {
  std::string topic;        // "gustguard/state", "gustguard/status/plant"
  std::string table;        // "state", "status_plant"
  std::string schema_name;  // "gustguard.msg.State"
  Columns columns;
};

// Every channel of a run, in a fixed order: the data topics, then each service's status.
const std::vector<TopicInfo>& topics();
const TopicInfo* find_topic(std::string_view topic);
const TopicInfo* find_table(std::string_view table);

// The JSON Schema (draft 2020-12, type object) of a channel's messages.
std::string json_schema(const TopicInfo& t);

// `values` in the order of t.columns (what dds::fields::visit gives) as one JSON object.
// Throws std::invalid_argument if the count differs.
std::string encode(Columns columns, const std::vector<dds::fields::Value>& values);

template <class Msg>
std::vector<dds::fields::Value> values_of(const Msg& m) {
  std::vector<dds::fields::Value> v;
  v.reserve(dds::fields::Info<Msg>::kColumns.size());
  dds::fields::visit(m, [&](const std::string&, auto x) { v.emplace_back(x); });
  return v;
}

template <class Msg>
std::string to_json(const Msg& m) {
  return encode(Columns(dds::fields::Info<Msg>::kColumns), values_of(m));
}

}  // namespace gustguard::view
