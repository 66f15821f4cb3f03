#pragma once
// Typed, validated reading of YAML configuration. Every value is read through a ConfigReader,
// which remembers which keys were consumed; finish() refuses the keys nobody asked for. Every
// error names the file, the key (dotted path), its line and what was expected.
#include <yaml-cpp/yaml.h>

#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace gustguard::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, int line, std::string expected);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }  // 1-based; 0 when not known

 private:
  std::string file_, key_;
  int line_;
};

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // lo itself excluded
  bool hi_open = false;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() {
    return {0.0, std::numeric_limits<double>::infinity(), false, false};
  }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  std::string describe() const;
  bool contains(double v) const;
};

class ConfigReader {
 public:
  // Parses `path`; a missing, unreadable or unparsable file (or a directory), a key given twice
  // in one map and a key that is not a name are ConfigErrors naming the path.
  explicit ConfigReader(const std::string& path);
  // Reads from text (for tests and overrides); `origin` stands in for the file name.
  ConfigReader(const std::string& text, const std::string& origin, bool from_text);

  const std::string& file() const { return file_; }
  bool has(const std::string& key) const;

  // Numbers: must be finite and in range. A key absent from the file gives the default, or an
  // error when there is none.
  double number(const std::string& key, std::optional<double> def, Range r = {});
  long integer(const std::string& key, std::optional<long> def, Range r = {});
  std::string string(const std::string& key, std::optional<std::string> def,
                     const std::vector<std::string>& allowed = {});
  bool boolean(const std::string& key, std::optional<bool> def);
  std::vector<double> numbers(const std::string& key, std::optional<std::vector<double>> def,
                              size_t size, Range r = {});
  // A scalar that is either a number or one of `words`; returns the word or "" with *value set.
  std::string number_or_word(const std::string& key, std::optional<double> def, double* value,
                             const std::vector<std::string>& words, Range r = {});
  // Keys of a map node (consumed as a whole by the caller key by key).
  std::vector<std::string> keys(const std::string& key);

  // Refuses every key in the file that no call above consumed.
  void finish() const;
  // Every key a call above asked for (given or not) and its parents.
  const std::set<std::string>& consumed() const { return used_; }

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  int line_of(const std::string& key) const;

 private:
  YAML::Node find(const std::string& key) const;
  // Refuses a key given twice in one map and a key that is not a plain name.
  void check_keys(const YAML::Node& n, const std::string& prefix) const;
  void mark(const std::string& key);
  void collect(const YAML::Node& n, const std::string& prefix,
               std::vector<std::pair<std::string, int>>* out) const;

  std::string file_;
  YAML::Node root_;
  std::set<std::string> used_;
};

}  // namespace gustguard::config
