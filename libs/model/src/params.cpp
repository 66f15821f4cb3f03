#include "gustguard/model/params.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <vector>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"

namespace gustguard::model {
namespace {

using config::ConfigError;
using config::ConfigReader;
using config::Range;

struct Field {
  const char* key;
  double Params::*member;
  Range range;
};

// Every scalar parameter with the range a physical wing can have.
const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"U", &Params::U, Range::positive()},
      {"rho", &Params::rho, Range::positive()},
      {"b", &Params::b, Range::positive()},
      {"s", &Params::s, Range::positive()},
      {"a_e", &Params::a_e, Range::closed(-1.0, 1.0)},
      {"m_t", &Params::m_t, Range::positive()},
      {"m_w", &Params::m_w, Range::positive()},
      {"x_cg", &Params::x_cg, Range::non_negative()},
      {"I_cg", &Params::I_cg, Range::positive()},
      {"c_h", &Params::c_h, Range::non_negative()},
      {"c_a", &Params::c_a, Range::non_negative()},
      {"k_h0", &Params::k_h0, Range::positive()},
      {"k_h2", &Params::k_h2, {}},
      {"c_la", &Params::c_la, {}},
      {"c_lb", &Params::c_lb, {}},
      {"c_mb", &Params::c_mb, {}},
      {"w_c", &Params::w_c, Range::positive()},
      {"beta_max", &Params::beta_max, {0.0, 1.5, true, false}},
  };
  return f;
}

void check_consistency(const Params& p, const std::string& origin) {
  if (p.m_w > p.m_t) {
    throw ConfigError(origin, "m_w", 0, "wing mass must not exceed the plunging mass m_t");
  }
  const double det = p.m_t * p.I_a() - std::pow(p.m_w * p.x_a() * p.b, 2);
  if (!(det > 0.0))
    throw ConfigError(origin, "I_cg", 0, "the mass matrix must be positive definite");
}

}  // namespace

const char* to_string(GustCoupling c) { return c == GustCoupling::kPaper ? "paper" : "aero_only"; }

std::string params_dir() { return config::data_dir("params", "GUSTGUARD_PARAMS_DIR"); }

Params load_params(const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       name_or_path.ends_with(".yaml") || name_or_path.ends_with(".yml");
  const std::string path = is_path ? name_or_path : params_dir() + "/" + name_or_path + ".yaml";
  ConfigReader r(path);
  Params p;
  p.source_file = std::filesystem::absolute(path).string();
  p.name = r.string("name", std::filesystem::path(path).stem().string());
  r.string("description", std::string());
  const std::string coupling =
      r.string("gust_coupling", std::string("paper"), {"paper", "aero_only"});
  p.gust_coupling = coupling == "paper" ? GustCoupling::kPaper : GustCoupling::kAeroOnly;
  for (const Field& f : fields()) {
    const std::string k = f.key;
    p.*(f.member) = r.number(k + ".value", std::nullopt, f.range);
    r.string(k + ".unit", std::string());
    r.string(k + ".source", std::string());
  }
  const std::vector<double> ka = r.numbers("k_a.value", std::nullopt, 5);
  if (!(ka[0] > 0.0)) r.fail("k_a.value", "expected the linear pitch stiffness k_a[0] > 0");
  for (size_t i = 0; i < 5; ++i) p.k_a[i] = ka[i];
  r.string("k_a.unit", std::string());
  r.string("k_a.source", std::string());
  r.finish();
  check_consistency(p, path);
  return p;
}

bool scalar_parameter(const Params& p, const std::string& key, double* value) {
  for (const Field& f : fields()) {
    if (key == f.key) {
      *value = p.*(f.member);
      return true;
    }
  }
  return false;
}

std::string ka_key(int i) { return "k_a.c" + std::to_string(i); }

void apply_overrides(Params& p, const std::map<std::string, double>& overrides,
                     const std::string& origin, const std::string& prefix) {
  for (const auto& [key, value] : overrides) {
    bool found = false;
    for (int i = 0; i < 5; ++i) {
      if (key != ka_key(i)) continue;
      if (!std::isfinite(value) || (i == 0 && !(value > 0.0))) {
        throw ConfigError(origin, prefix + ".k_a", 0,
                          i == 0 ? "expected the linear pitch stiffness k_a[0] > 0"
                                 : "expected finite coefficients");
      }
      p.k_a[static_cast<size_t>(i)] = value;
      found = true;
    }
    for (const Field& f : fields()) {
      if (key == f.key) {
        if (!f.range.contains(value)) {
          throw ConfigError(origin, prefix + "." + key, 0,
                            "expected a number " + f.range.describe());
        }
        p.*(f.member) = value;
        found = true;
      }
    }
    if (!found) {
      std::string known;
      for (const Field& f : fields()) known += std::string(f.key) + ", ";
      throw ConfigError(origin, prefix + "." + key, 0,
                        "a parameter of the wing: one of " + known + "k_a (a list of five)");
    }
  }
  check_consistency(p, origin);
}

}  // namespace gustguard::model
