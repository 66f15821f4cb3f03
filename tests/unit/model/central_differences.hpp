#pragma once
// The model's derivatives against central differences, the one check for the wing's Jacobians
// (test_model.cpp) and for RK4's sensitivities (test_rk4.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "gustguard/model/types.hpp"

namespace gustguard::test {

// A map of state and input that gives its Jacobians in A and B when they are not null.
using StateMap = std::function<model::State(const model::State&, double, model::StateJacobian*,
                                            model::InputJacobian*)>;

// Central differences of F in each state and in the input: a relative tolerance of 1e-6, floored
// for structurally tiny entries; `what` names the map in a failure.
inline void expect_jacobians_match(const StateMap& F, const model::State& x, double u,
                                   const char* what) {
  using model::kNx;
  using model::State;
  model::StateJacobian A;
  model::InputJacobian B;
  F(x, u, &A, &B);
  for (int j = 0; j < kNx; ++j) {
    const double h = 1e-6 * std::max(1.0, std::fabs(x[j]));
    State xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const State fd = (F(xp, u, nullptr, nullptr) - F(xm, u, nullptr, nullptr)) / (2 * h);
    for (int r = 0; r < kNx; ++r) {
      const double scale =
          std::max(std::fabs(fd[r]), 1e-3 * A.row(r).cwiseAbs().maxCoeff() + 1e-12);
      EXPECT_LE(std::fabs(A(r, j) - fd[r]) / scale, 1e-6)
          << what << ": A(" << r << ", " << j << ")";
    }
  }
  const double h = 1e-6;
  const State fdu = (F(x, u + h, nullptr, nullptr) - F(x, u - h, nullptr, nullptr)) / (2 * h);
  for (int r = 0; r < kNx; ++r) {
    EXPECT_NEAR(B[r], fdu[r], 1e-6 * std::max(1.0, std::fabs(fdu[r])))
        << what << ": B(" << r << ")";
  }
}

}  // namespace gustguard::test
