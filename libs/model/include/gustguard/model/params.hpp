#pragma once
// The wing's parameter set as data: loaded from a YAML file (deploy/params/<name>.yaml) by name
// or by path, validated on load.
#include <array>
#include <map>
#include <string>

namespace gustguard::model {

// How the 1-cos gust enters (docs/model.md, "Equations": M_k).
enum class GustCoupling {
  kPaper,    // the whole restoring moment at the disturbed angle: M_k = k_a(a_w) a_w
  kAeroOnly  // the physical reading: M_k = k_a(alpha) alpha, a_w only in L and M
};

struct Params {
  std::string name = "paper";
  std::string source_file;  // where it was loaded from ("" = built-in defaults)

  double U = 15.0;       // [m/s] free-stream speed
  double rho = 1.225;    // [kg/m^3]
  double b = 0.135;      // [m] semichord
  double s = 0.6;        // [m] span
  double a_e = -0.6847;  // [-] elastic axis, fraction of semichord from mid-chord
  double m_t = 12.387;   // [kg] plunging mass
  double m_w = 2.049;    // [kg] wing mass
  double x_cg = 0.0873;  // [m] centre of mass behind the leading edge
  double I_cg = 0.0517;  // [kg m^2] pitch inertia about the centre of mass
  double c_h = 27.43;    // [kg/s] plunge damping
  double c_a = 0.036;    // [kg m^2/s] pitch damping
  double k_h0 = 2844.4;  // [N/m] linear plunge stiffness
  double k_h2 = 0.9;     // [1/m^2] k_h(h) = k_h0 (1 + k_h2 h^2)
  std::array<double, 5> k_a = {2.82, -22.1, 1315.5, -8580.0,
                               17289.7};  // k_a(a) = k_a[0] (1 + k_a[1] a + ...) [N m/rad]
  double c_la = 6.28;                     // [1/rad] lift slope
  double c_lb = 3.358;                    // [1/rad] lift per flap deflection
  double c_mb = -0.635;                   // [1/rad] moment per flap deflection
  double w_c = 60.0;                      // [rad/s] actuator bandwidth
  double beta_max = 0.17453292519943295;  // [rad] |beta|, |beta_c| limit (10 deg)
  GustCoupling gust_coupling = GustCoupling::kPaper;

  // Derived (docs/model.md): x_a = (x_cg - (b + a_e b)) / b, I_a = I_cg + m_w x_a^2 b^2.
  double x_a() const { return (x_cg - (b + a_e * b)) / b; }
  double I_a() const { return I_cg + m_w * x_a() * x_a() * b * b; }
  double c_ma() const { return (0.5 + a_e) * c_la; }
};

// Loads a parameter set: `name_or_path` is a file path (contains '/' or ends in .yaml) or the
// name of a set in params_dir(). Throws config::ConfigError with file, key, line.
Params load_params(const std::string& name_or_path);

// The override key of k_a's coefficient i (0-4): "k_a.c0" ... "k_a.c4". A scenario gives k_a as
// its list of five; the overrides hold one entry per coefficient.
std::string ka_key(int i);

// Applies "key: value" overrides (scenario `parameter_overrides`, `plant.parameter_overrides`)
// and re-validates: every scalar parameter by name, k_a by ka_key(i). `origin` names the file
// they came from for error messages.
void apply_overrides(Params& p, const std::map<std::string, double>& overrides,
                     const std::string& origin, const std::string& prefix = "parameter_overrides");

// The value of a scalar parameter by its key (U, c_a, w_c, ...; not k_a); false when `key` names
// none.
bool scalar_parameter(const Params& p, const std::string& key, double* value);

// The directory that holds the named parameter sets: $GUSTGUARD_PARAMS_DIR, else the
// executable's ../share/gustguard/params (config::data_dir).
std::string params_dir();

const char* to_string(GustCoupling c);

}  // namespace gustguard::model
