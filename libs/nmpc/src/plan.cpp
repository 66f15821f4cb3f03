#include "gustguard/nmpc/plan.hpp"

namespace gustguard::nmpc {

const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSuccess:
      return "success";
    case SolveStatus::kAcceptable:
      return "acceptable";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kFailed:
      return "failed";
    case SolveStatus::kNotSolved:
      return "not_solved";
    case SolveStatus::kTimeLimit:
      return "time_limit";
  }
  return "unknown";
}

}  // namespace gustguard::nmpc
