#pragma once
// Solver's state behind its interface: the Ipopt application, its options, the TNLP adapter and
// the warm-start bookkeeping. Internal to libs/nmpc.
#include <IpIpoptApplication.hpp>
#include <memory>

#include "gustguard/nmpc/solver.hpp"
#include "ipopt_options.hpp"
#include "tnlp_base.hpp"

namespace gustguard::nmpc {

struct Solver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<detail::TnlpBase> tnlp;
  std::unique_ptr<detail::IpoptSettings> settings;
  bool warm_next = false;    // the next solve may warm-start
  int last_iterations = 0;   // of the previous solve
  bool solved_once = false;  // OptimizeTNLP has run (ReOptimizeTNLP needs it)
};

}  // namespace gustguard::nmpc
