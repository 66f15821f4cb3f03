#pragma once
// The key table's public face: what docs/scenario.md and the tests see of each declared scenario
// key and cross-key rule (libs/scenario/src/keys.cpp declares them; load_scenario reads through
// them and to_json dumps through them).
#include <set>
#include <string>
#include <vector>

namespace gustguard::scenario {

struct KeyDoc {
  std::string name;          // dotted, as in the file
  std::string type;          // number, whole number, word, true or false, ...
  std::string unit;          // "" when it has none
  std::string rule;          // the range or the words it takes
  std::string default_text;  // what an absent key gives ("required" when it must be there)
  std::string when;          // read only then ("" : always)
  std::string help;
};
struct RuleDoc {
  std::string key;  // the key its error names
  std::string text;
};

std::vector<KeyDoc> key_docs();
std::vector<RuleDoc> rule_docs();
// Whether `key` (dotted) is declared, or lies under a declared map (parameter_overrides.U).
bool is_declared(const std::string& key);
// Throws std::logic_error naming the first key of `read` (ConfigReader::consumed(): the keys
// load_scenario asked for and their parents) that is neither declared nor a parent of a
// declared key: a read around the table is the loader's error, never the file's.
void require_declared(const std::set<std::string>& read);
// docs/scenario.md: every key with its rules, the cross-key rules and the schemes
// (gustguard-sim --scenario-keys-md prints it; a unit test holds the page to it).
std::string scenario_keys_markdown();

}  // namespace gustguard::scenario
