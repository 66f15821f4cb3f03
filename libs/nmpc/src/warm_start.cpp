#include "warm_start.hpp"

#include <algorithm>
#include <utility>

namespace gustguard::nmpc::detail {

using model::kNx;

namespace {

// Multiple shooting's slacks one step ahead, the last repeated.
void shift_slacks(const Ocp& ocp, const std::vector<double>& src, std::vector<double>* dst) {
  const int N = ocp.horizon();
  for (int i = 1; i < N; ++i) (*dst)[ocp.is(i)] = src[ocp.is(i + 1)];
  (*dst)[ocp.is(N)] = src[ocp.is(N)];
}

// Single shooting's inputs and slacks one step ahead, the last repeated.
void shift_inputs_and_slacks(const CondensedOcp& ocp, const std::vector<double>& src,
                             std::vector<double>* dst) {
  const int N = ocp.horizon();
  for (int i = 0; i < N - 1; ++i) (*dst)[ocp.iu(i)] = src[ocp.iu(i + 1)];
  (*dst)[ocp.iu(N - 1)] = src[ocp.iu(N - 1)];
  for (int i = 1; i < N; ++i) (*dst)[ocp.is(i)] = src[ocp.is(i + 1)];
  (*dst)[ocp.is(N)] = src[ocp.is(N)];
}

}  // namespace

void shift_solution(const Ocp& ocp, const PrimalDual& sol, PrimalDual* start, bool rollout) {
  const int N = ocp.horizon(), S = Ocp::kStage;
  std::copy(sol.x.begin() + S, sol.x.begin() + S * N, start->x.begin());
  std::copy(sol.x.begin() + S * N, sol.x.begin() + S * N + kNx, start->x.begin() + S * (N - 1));
  start->x[ocp.iu(N - 1)] = sol.x[ocp.iu(N - 1)];
  model::State xn;
  // The old last interval becomes the new interval N-1.
  ocp.shoot(N - 1, ocp.state(sol.x.data(), N), ocp.input(sol.x.data(), N - 1), &xn, nullptr,
            nullptr);
  for (int j = 0; j < kNx; ++j) start->x[ocp.ix(N) + j] = xn[j] / Ocp::kWx[j];
  shift_slacks(ocp, sol.x, &start->x);
  if (rollout) {
    // States re-simulated from the new measurement under the shifted inputs: the starting
    // point then meets the dynamics, and only the slacks need to follow the pitch.
    model::State x = ocp.x0();
    for (int i = 0; i < N; ++i) {
      model::State xn;
      ocp.shoot(i, x, ocp.input(start->x.data(), i), &xn, nullptr, nullptr);
      x = xn;
      for (int j = 0; j < kNx; ++j) start->x[ocp.ix(i + 1) + j] = x[j] / Ocp::kWx[j];
      const double a = x[model::kAlpha];
      const TightenedBounds& b = ocp.bounds();
      start->x[ocp.is(i + 1)] = std::max({0.0, a - b.hi(i + 1), b.lo(i + 1) - a});
    }
  }
  // The measurement replaces the shifted first state (a fixed variable).
  for (int j = 0; j < kNx; ++j) start->x[ocp.ix(0) + j] = ocp.x0()[j] / Ocp::kWx[j];
  for (auto [src, dst] : {std::pair{&sol.zl, &start->zl}, std::pair{&sol.zu, &start->zu}}) {
    std::copy(src->begin() + S, src->begin() + S * N + kNx, dst->begin());
    (*dst)[ocp.iu(N - 1)] = (*src)[ocp.iu(N - 1)];
    std::copy(src->begin() + S * N, src->begin() + S * N + kNx, dst->begin() + S * N);
    shift_slacks(ocp, *src, dst);
  }
  std::copy(sol.lam.begin() + kNx, sol.lam.begin() + kNx * N, start->lam.begin());
  std::copy(sol.lam.begin() + kNx * (N - 1), sol.lam.begin() + kNx * N,
            start->lam.begin() + kNx * (N - 1));
  const int p = kNx * N;
  std::copy(sol.lam.begin() + p + 2, sol.lam.end(), start->lam.begin() + p);
  std::copy(sol.lam.end() - 2, sol.lam.end(), start->lam.end() - 2);
}

void shift_solution(CondensedOcp& ocp, const PrimalDual& sol, PrimalDual* start) {
  const int N = ocp.horizon();
  for (auto [src, dst] : {std::pair{&sol.x, &start->x}, std::pair{&sol.zl, &start->zl},
                          std::pair{&sol.zu, &start->zu}}) {
    shift_inputs_and_slacks(ocp, *src, dst);
  }
  ocp.slacks_from_violation(start->x.data());
  std::copy(sol.lam.begin() + 2, sol.lam.end(), start->lam.begin());
  std::copy(sol.lam.end() - 2, sol.lam.end(), start->lam.begin() + 2 * (N - 1));
}

}  // namespace gustguard::nmpc::detail
