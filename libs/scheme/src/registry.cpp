#include <stdexcept>

#include "gustguard/scheme/control_scheme.hpp"

namespace gustguard::scheme {

std::unique_ptr<ControlScheme> make_scheme(const scenario::Scenario& s) {
  const std::string& n = s.controller.scheme;
  if (n == "open_loop") return std::make_unique<OpenLoop>();
  throw std::invalid_argument("scheme '" + n + "' is not built into this version");
}

}  // namespace gustguard::scheme
