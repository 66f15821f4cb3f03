#pragma once
// The key table (keys.cpp): one entry per scenario key, binding its dotted name to its member of
// Scenario with how it is read, checked, documented and dumped. Private to libs/scenario.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::scenario::detail {

struct Key {
  std::string name;                                        // dotted
  std::string type, unit, rule, default_text, when, help;  // for docs/scenario.md
  // Read (and dumped) only when this holds of what was read before it; empty: always.
  std::function<bool(const Scenario&)> applies;
  std::function<void(config::ConfigReader&, Scenario&)> read;
  // The manifest's value (to_json); a null value is left out.
  std::function<nlohmann::json(const Scenario&)> dump;
  bool map = false;  // its sub-keys are names of the file's choosing (parameter_overrides)
};

// A rule across keys, checked right after `key` is read (when it applies); its error names
// `key`.
struct Rule {
  std::string key;
  std::string text;  // for docs/scenario.md
  std::function<void(config::ConfigReader&, const Scenario&)> check;
};

// In reading order: a key's rule and default may use the keys above it.
const std::vector<Key>& keys();
const std::vector<Rule>& rules();

}  // namespace gustguard::scenario::detail
