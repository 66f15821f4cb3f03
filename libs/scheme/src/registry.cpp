#include <stdexcept>

#include "gustguard/scheme/control_scheme.hpp"
#include "gustguard/scheme/pitch_damper.hpp"
#include "gustguard/scheme/staged_scheme.hpp"

namespace gustguard::scheme {

// The one place a scheme is registered: scenario::known_schemes() lists the names the scenario
// validator accepts; this builds them. See docs/extending.md.
std::unique_ptr<ControlScheme> make_scheme(const scenario::Scenario& s) {
  const std::string& n = s.controller.scheme;
  if (n == "open_loop") return std::make_unique<OpenLoop>();
  if (n == "nmpc" || n == "robust_nmpc" || n == "indi_robust_nmpc" ||
      n == "disturbance_aware_nmpc" || n == "preview_nmpc") {
    return std::make_unique<StagedScheme>(s);
  }
  if (n == "pitch_damper") return std::make_unique<PitchDamper>(s);
  throw std::invalid_argument("no control scheme named '" + n + "' is registered");
}

}  // namespace gustguard::scheme
