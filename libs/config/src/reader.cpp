#include "gustguard/config/reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace gustguard::config {
namespace {

std::string format_message(const std::string& file, const std::string& key, int line,
                           const std::string& expected) {
  std::ostringstream o;
  o << file;
  if (line > 0) o << ":" << line;
  o << ": ";
  if (!key.empty()) o << "key '" << key << "': ";
  o << expected;
  return o.str();
}

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string shown(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key, int line, std::string expected)
    : std::runtime_error(format_message(file, key, line, expected)),
      file_(std::move(file)),
      key_(std::move(key)),
      line_(line) {}

std::string Range::describe() const {
  std::ostringstream o;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    o << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  } else if (has_lo) {
    o << (lo_open ? "> " : ">= ") << lo;
  } else if (has_hi) {
    o << (hi_open ? "< " : "<= ") << hi;
  } else {
    o << "finite";
  }
  return o.str();
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

ConfigReader::ConfigReader(const std::string& path) : file_(path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw ConfigError(path, "", 0, "file not found");
  if (!std::filesystem::is_regular_file(st)) {
    throw ConfigError(path, "", 0,
                      std::filesystem::is_directory(st)
                          ? "a directory, expected a YAML file"
                          : "not a regular file, expected a YAML file");
  }
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path, "", 0, "cannot be read (" + std::string(std::strerror(errno)) + ")");
  try {
    root_ = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", e.mark.line + 1, "not valid YAML: " + e.msg);
  } catch (const std::exception& e) {
    throw ConfigError(path, "", 0, std::string("cannot be read: ") + e.what());
  }
  if (root_.IsNull()) root_ = YAML::Node(YAML::NodeType::Map);
  if (!root_.IsMap()) throw ConfigError(path, "", 1, "expected a map of keys at the top level");
  check_keys(root_, "");
}

ConfigReader::ConfigReader(const std::string& text, const std::string& origin, bool)
    : file_(origin) {
  try {
    root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin, "", e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  if (root_.IsNull()) root_ = YAML::Node(YAML::NodeType::Map);
  if (!root_.IsMap()) throw ConfigError(origin, "", 1, "expected a map of keys at the top level");
  check_keys(root_, "");
}

void ConfigReader::check_keys(const YAML::Node& n, const std::string& prefix) const {
  // yaml-cpp keeps every pair of a map, and a lookup finds the first of two equal keys: a
  // repeated key would silently lose its second value.
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) check_keys(n[i], prefix + "[" + std::to_string(i) + "]");
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> seen;  // key -> its line (1-based)
  for (const auto& kv : n) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) {
      throw ConfigError(file_, prefix, line, "expected a name as key, got " + shown(kv.first));
    }
    const std::string k = kv.first.Scalar();
    const std::string path = prefix.empty() ? k : prefix + "." + k;
    if (const auto it = seen.find(k); it != seen.end()) {
      throw ConfigError(
          file_, path, line,
          "given twice (first at line " + std::to_string(it->second) + "); expected each key once");
    }
    seen.emplace(k, line);
    check_keys(kv.second, path);
  }
}

YAML::Node ConfigReader::find(const std::string& key) const {
  // yaml-cpp's Node::operator= writes through to the referenced node and the non-const
  // operator[] inserts: walk with const lookups and reset().
  YAML::Node cur;
  cur.reset(root_);
  for (const std::string& part : split(key)) {
    if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& c = cur;
    const YAML::Node next = c[part];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    cur.reset(next);
  }
  return cur;
}

bool ConfigReader::has(const std::string& key) const {
  const YAML::Node n = find(key);
  return n.IsDefined() && !n.IsNull();
}

int ConfigReader::line_of(const std::string& key) const {
  const YAML::Node n = find(key);
  if (!n.IsDefined()) return 0;
  return n.Mark().line + 1;
}

void ConfigReader::fail(const std::string& key, const std::string& expected) const {
  throw ConfigError(file_, key, line_of(key), expected);
}

void ConfigReader::mark(const std::string& key) {
  // A key and all its parents are consumed.
  std::string prefix;
  for (const std::string& part : split(key)) {
    prefix = prefix.empty() ? part : prefix + "." + part;
    used_.insert(prefix);
  }
}

double ConfigReader::number(const std::string& key, std::optional<double> def, Range r) {
  const YAML::Node n = find(key);
  mark(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!def) fail(key, "a required number is missing (expected a number " + r.describe() + ")");
    return *def;
  }
  if (!n.IsScalar()) fail(key, "expected a number " + r.describe() + ", got " + shown(n));
  double v = 0.0;
  const std::string& s = n.Scalar();
  try {
    size_t pos = 0;
    // yaml-cpp accepts .inf/.nan spellings; std::stod accepts inf/nan: both end up non-finite.
    if (s == ".inf" || s == ".Inf" || s == "+.inf") {
      v = std::numeric_limits<double>::infinity();
    } else if (s == "-.inf" || s == "-.Inf") {
      v = -std::numeric_limits<double>::infinity();
    } else if (s == ".nan" || s == ".NaN" || s == ".NAN") {
      v = std::numeric_limits<double>::quiet_NaN();
    } else {
      v = std::stod(s, &pos);
      if (pos != s.size()) throw std::invalid_argument(s);
    }
  } catch (const std::exception&) {
    fail(key, "expected a number " + r.describe() + ", got " + shown(n));
  }
  if (!std::isfinite(v)) fail(key, "expected a finite number " + r.describe() + ", got " + s);
  if (!r.contains(v)) fail(key, "expected a number " + r.describe() + ", got " + s);
  return v;
}

long ConfigReader::integer(const std::string& key, std::optional<long> def, Range r) {
  const YAML::Node n = find(key);
  if (!n.IsDefined() || n.IsNull()) {
    mark(key);
    if (!def) fail(key, "a required whole number is missing (expected " + r.describe() + ")");
    return *def;
  }
  const double v = number(key, std::nullopt, r);
  if (v != std::floor(v) || std::fabs(v) > 9.0e15) {
    fail(key, "expected a whole number " + r.describe() + ", got " + n.Scalar());
  }
  return static_cast<long>(v);
}

std::string ConfigReader::string(const std::string& key, std::optional<std::string> def,
                                 const std::vector<std::string>& allowed) {
  const YAML::Node n = find(key);
  mark(key);
  std::string choices;
  for (const auto& a : allowed) choices += (choices.empty() ? "" : ", ") + a;
  const std::string what = allowed.empty() ? "a string" : "one of: " + choices;
  if (!n.IsDefined() || n.IsNull()) {
    if (!def) fail(key, "a required value is missing (expected " + what + ")");
    return *def;
  }
  if (!n.IsScalar()) fail(key, "expected " + what + ", got " + shown(n));
  const std::string v = n.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || (a == v);
    if (!ok) fail(key, "expected " + what + ", got '" + v + "'");
  }
  return v;
}

bool ConfigReader::boolean(const std::string& key, std::optional<bool> def) {
  const YAML::Node n = find(key);
  mark(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!def) fail(key, "a required value is missing (expected true or false)");
    return *def;
  }
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
  }
  fail(key, "expected true or false, got " + shown(n));
}

std::vector<double> ConfigReader::numbers(const std::string& key,
                                          std::optional<std::vector<double>> def, size_t size,
                                          Range r) {
  const YAML::Node n = find(key);
  mark(key);
  const std::string what = "a list of " + std::to_string(size) + " numbers " + r.describe();
  if (!n.IsDefined() || n.IsNull()) {
    if (!def) fail(key, "a required value is missing (expected " + what + ")");
    return *def;
  }
  if (!n.IsSequence() || n.size() != size) fail(key, "expected " + what + ", got " + shown(n));
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    double v = 0.0;
    bool ok = e.IsScalar();
    if (ok) {
      try {
        size_t pos = 0;
        v = std::stod(e.Scalar(), &pos);
        ok = pos == e.Scalar().size();
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || !r.contains(v)) {
      throw ConfigError(file_, key + "[" + std::to_string(i) + "]", e.Mark().line + 1,
                        "expected " + what + ", got " + shown(e));
    }
    out.push_back(v);
  }
  return out;
}

std::string ConfigReader::number_or_word(const std::string& key, std::optional<double> def,
                                         double* value, const std::vector<std::string>& words,
                                         Range r) {
  const YAML::Node n = find(key);
  if (n.IsDefined() && n.IsScalar()) {
    for (const auto& w : words) {
      if (n.Scalar() == w) {
        mark(key);
        return w;
      }
    }
  }
  try {
    *value = number(key, def, r);
  } catch (const ConfigError& e) {
    if (!n.IsDefined()) throw;  // required and absent: that error as it is
    std::string choices;
    for (const auto& w : words) choices += " or '" + w + "'";
    // The number's own complaint (not finite, out of range) after the choices.
    const std::string what = e.what();
    const std::string tag = "key '" + key + "': ";
    const size_t at = what.find(tag);
    const std::string detail = at == std::string::npos ? "" : what.substr(at + tag.size());
    fail(key, "expected a number " + r.describe() + choices +
                  (n.IsScalar() ? ", got '" + n.Scalar() + "'" : "") +
                  (detail.empty() ? "" : " (" + detail + ")"));
  }
  return "";
}

std::vector<std::string> ConfigReader::keys(const std::string& key) {
  const YAML::Node n = find(key);
  mark(key);
  std::vector<std::string> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsMap()) fail(key, "expected a map of keys, got " + shown(n));
  for (const auto& kv : n) out.push_back(kv.first.as<std::string>());
  return out;
}

void ConfigReader::collect(const YAML::Node& n, const std::string& prefix,
                           std::vector<std::pair<std::string, int>>* out) const {
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string k =
        prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    out->emplace_back(k, kv.first.Mark().line + 1);
    collect(kv.second, k, out);
  }
}

void ConfigReader::finish() const {
  std::vector<std::pair<std::string, int>> all;
  collect(root_, "", &all);
  for (const auto& [k, line] : all) {
    if (used_.count(k) == 0) {
      // A key under a consumed leaf (e.g. a map where a number was expected) was reported there.
      throw ConfigError(file_, k, line, "unknown key");
    }
  }
}

}  // namespace gustguard::config
