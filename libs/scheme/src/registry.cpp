#include <stdexcept>

#include "gustguard/scenario/schemes.hpp"
#include "gustguard/scheme/control_scheme.hpp"
#include "gustguard/scheme/pitch_damper.hpp"
#include "gustguard/scheme/staged_scheme.hpp"

namespace gustguard::scheme {

// A scheme is declared once, by its entry in the scheme table (scenario/schemes.hpp,
// libs/scenario/src/schemes.cpp): its name, its properties and the class built here for it.
// This is the one place that maps a class of the table to its C++ class: a new staged scheme
// adds nothing here, a scheme of a new class one case. See docs/extending.md.
std::unique_ptr<ControlScheme> make_scheme(const scenario::Scenario& s) {
  switch (scenario::scheme_info(s).builds) {
    case scenario::SchemeClass::kOpenLoop:
      return std::make_unique<OpenLoop>();
    case scenario::SchemeClass::kStaged:
      return std::make_unique<StagedScheme>(s);
    case scenario::SchemeClass::kPitchDamper:
      return std::make_unique<PitchDamper>(s);
  }
  throw std::invalid_argument("no class is registered for scheme '" + s.controller.scheme + "'");
}

}  // namespace gustguard::scheme
