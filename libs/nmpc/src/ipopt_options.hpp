#pragma once
// The solver's Ipopt options (docs/nmpc.md, "Ipopt options"): the base set, and per start mode
// the options that switch with it. Internal to libs/nmpc.
#include <IpIpoptApplication.hpp>
#include <string>

#include "gustguard/nmpc/solver.hpp"
#include "warm_start.hpp"

namespace gustguard::nmpc::detail {

// "hessian_approximation ..." (and hessian_constant) lines for the Hessian mode.
std::string hessian_options(HessianMode h, Formulation f);

// Sets "name value" lines with the type Ipopt registered for each name. Unlike
// OptionsList::ReadFromStream, which sets options so that they cannot be overwritten, this lets a
// later call change them (warm and cold starts switch options). Returns the first bad line.
std::string set_options(Ipopt::IpoptApplication* app, const std::string& text);

class IpoptSettings {
 public:
  // Sets the base options and checks every start mode's once (std::invalid_argument names a bad
  // option); the application is then in the cold mode.
  IpoptSettings(Ipopt::IpoptApplication* app, const SolverOptions& o);

  // Switches to the options of mode m if they are not set already (a tuned solver only). Ipopt's
  // option list copies the strings: a switch allocates, a solve in the same mode does not.
  void use(StartMode m);

 private:
  void set(const std::string& text);

  Ipopt::IpoptApplication* app_;
  bool tuned_;
  StartMode mode_ = StartMode::kCold;
  std::string full_text_, primal_text_, cold_text_;  // the three start modes' options
};

}  // namespace gustguard::nmpc::detail
