#include "gustguard/nmpc/plan.hpp"

#include <iterator>

namespace gustguard::nmpc {

const char* to_string(SolveStatus s) {
  // By the enum's value, 0 .. kLastSolveStatus.
  static constexpr const char* kNames[] = {"success", "acceptable", "max_iterations", "infeasible",
                                           "failed",  "not_solved", "time_limit"};
  static_assert(std::size(kNames) == static_cast<size_t>(kLastSolveStatus) + 1);
  const auto i = static_cast<size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

}  // namespace gustguard::nmpc
