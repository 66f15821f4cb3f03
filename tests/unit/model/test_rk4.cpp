// The one integrator (libs/model/rk4.hpp) against exact solutions, and its sensitivities against
// central differences.
//
// With k_h2 = 0, k_a = c0 and no gust the wing is linear, x' = A x + B beta_c (+ E d(t) with an
// added acceleration), so its exact solution is a matrix exponential (Eigen's MatrixFunctions,
// accurate to rounding): RK4's trajectory must converge to it at order 4, and one RK4 step of a
// linear system is a known polynomial in h A, which the state and the sensitivities must equal.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "central_differences.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "paper_params.hpp"

using namespace gustguard::model;
using gustguard::test::expect_jacobians_match;
using gustguard::test::paper_params;

namespace {

// Equal to the bit (a NaN or a signed zero would show too).
template <typename M>
::testing::AssertionResult same_bits(const M& a, const M& b) {
  for (int i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a.data()[i]) != std::bit_cast<std::uint64_t>(b.data()[i])) {
      return ::testing::AssertionFailure()
             << "entry " << i << ": " << a.data()[i] << " against " << b.data()[i] << " (diff "
             << a.data()[i] - b.data()[i] << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// States over the range the controllers see (the open-loop gust peak is 24 deg; the NMPC tests
// start at 35 deg), flap within its limit.
struct Sampler {
  std::mt19937_64 rng{20261216};
  double uniform(double a) { return std::uniform_real_distribution<double>(-a, a)(rng); }
  State state() {
    State x;
    x << uniform(0.03), uniform(0.6), uniform(0.5), uniform(7.0), uniform(0.17);
    return x;
  }
};

// The paper's wing with its two springs made linear: exactly x' = A x + B beta_c without a gust
// (the model skips the disturbed angle's atan2 when g_w = 0).
Params linear_params() {
  Params p = paper_params();
  p.k_h2 = 0.0;
  p.k_a = {p.k_a[0], 0.0, 0.0, 0.0, 0.0};
  return p;
}

// The linear wing's exact solution with a constant flap command u and an added acceleration
// d(t) = d0 cos(w t) + d1 sin(w t) on [h'', alpha'']: z = [x; u; c; s], c = cos(w t),
// s = sin(w t), z' = M z, z(T) = exp(M T) z(0).
struct LinearWing {
  WingModel m{linear_params()};
  StateJacobian A;
  InputJacobian B;
  LinearWing() { m.derivative(State::Zero(), 0.0, 0.0, &A, &B); }

  State exact(const State& x0, double u, double T, double w = 0.0,
              const Eigen::Vector2d& d0 = Eigen::Vector2d::Zero(),
              const Eigen::Vector2d& d1 = Eigen::Vector2d::Zero()) const {
    Eigen::Matrix<double, 8, 8> M = Eigen::Matrix<double, 8, 8>::Zero();
    M.topLeftCorner<5, 5>() = A;
    M.block<5, 1>(0, 5) = B;
    M(kHdot, 6) = d0[0];
    M(kAlphadot, 6) = d0[1];
    M(kHdot, 7) = d1[0];
    M(kAlphadot, 7) = d1[1];
    M(6, 7) = -w;  // c' = -w s
    M(7, 6) = w;   // s' = w c
    Eigen::Matrix<double, 8, 1> z0;
    z0 << x0, u, 1.0, 0.0;
    const Eigen::Matrix<double, 8, 8> E = (M * T).exp();
    return (E * z0).head<5>();
  }
};

// The largest entry of |a - b|, each state scaled by its size over the run (m, rad, m/s, rad/s).
double scaled_error(const State& a, const State& b, const State& scale) {
  return ((a - b).cwiseAbs().array() / scale.array()).maxCoeff();
}

const State kScale = (State() << 0.01, 0.1, 0.1, 1.0, 0.05).finished();
const State kStart = (State() << 0.008, 0.12, -0.05, 0.6, 0.03).finished();  // [m, rad, ...]

TEST(Rk4, LinearWingMatchesItsExactSolution) {
  const LinearWing lw;
  // 1 s of the plant's 1 ms steps: the free response, then with a flap command held.
  for (const double u : {0.0, 0.1}) {
    State x = kStart;
    for (int k = 0; k < 1000; ++k) x = rk4_step(lw.m, x, u, k * 1e-3, 1e-3, Gust{});
    const State ref = lw.exact(kStart, u, 1.0);
    EXPECT_LT(scaled_error(x, ref, kScale), 1e-8)
        << "u " << u << ": " << x.transpose() << " against " << ref.transpose();
  }
  // A 10 ms shooting interval in 5 substeps of 2 ms from a random state: RK4's local error is
  // about (60 h)^5 / 120 = 2e-7 of the flap's state per substep (its mode at -60 1/s), a few 1e-6
  // over the interval at the largest states; Euler's would be (60 h)^2 / 2 = 7e-3.
  Sampler s;
  for (int k = 0; k < 50; ++k) {
    const State x0 = s.state();
    const double u = s.uniform(0.17);
    EXPECT_LT(scaled_error(rk4_steps(lw.m, x0, u, 2e-3, 5, nullptr), lw.exact(x0, u, 0.01), kScale),
              1e-5);
  }
}

// Error at T against the exact solution for steps h, h/2, h/4, h/8: each halving divides it by
// about 2^4 = 16.
void expect_fourth_order(const std::function<State(double h, int n)>& integrate, const State& exact,
                         const char* what) {
  const double T = 0.4;
  double previous = 0.0;
  for (int n = 50; n <= 400; n *= 2) {  // h = 8, 4, 2, 1 ms
    const double e = scaled_error(integrate(T / n, n), exact, kScale);
    ASSERT_GT(e, 1e-13) << what << ": the error must stay above rounding to show an order";
    if (previous > 0.0) {
      const double order = std::log2(previous / e);
      EXPECT_NEAR(order, 4.0, 0.15) << what << ": h " << T / n << " s, error " << e;
      std::printf("[ %s ] h %.4f s: error %.3g, order %.3f\n", what, T / n, e, order);
    }
    previous = e;
  }
}

TEST(Rk4, ConvergesAtFourthOrder) {
  const LinearWing lw;
  const double T = 0.4;
  expect_fourth_order(
      [&](double h, int n) {
        State x = kStart;
        for (int k = 0; k < n; ++k) x = rk4_step(lw.m, x, 0.1, k * h, h, Gust{});
        return x;
      },
      lw.exact(kStart, 0.1, T), "plant step, flap held");
  // An added acceleration that varies over each step: RK4 samples it at t, t + h/2 and t + h.
  const double w = 40.0;                                 // [rad/s]
  const Eigen::Vector2d d0(0.5, -60.0), d1(-0.2, 35.0);  // [m/s^2, rad/s^2]
  const auto d = [&](double t) {
    return Eigen::Vector2d(d0 * std::cos(w * t) + d1 * std::sin(w * t));
  };
  expect_fourth_order(
      [&](double h, int n) {
        std::vector<StepForcing> f(n);
        for (int k = 0; k < n; ++k) {
          f[k].accel = {d(k * h), d((k + 0.5) * h), d((k + 1) * h)};
          f[k].has_accel = true;
        }
        return rk4_steps(lw.m, kStart, -0.05, h, n, f.data());
      },
      lw.exact(kStart, -0.05, T, w, d0, d1), "substeps with a time-varying acceleration");
}

TEST(Rk4, OneStepOfTheLinearWingIsTheRk4Polynomial) {
  // For x' = A x + B u, RK4 gives x+ = P(hA) x + h Q(hA) B u with P(Z) = I + Z + Z^2/2 + Z^3/6 +
  // Z^4/24 and Q(Z) = I + Z/2 + Z^2/6 + Z^3/24; P is also the step's state sensitivity and
  // h Q B its input sensitivity.
  const LinearWing lw;
  Sampler s;
  for (const double h : {1e-3, 2e-3, 1e-2}) {
    const StateJacobian I = StateJacobian::Identity(), Z = h * lw.A, Z2 = Z * Z, Z3 = Z2 * Z;
    const StateJacobian P = I + Z + Z2 / 2.0 + Z3 / 6.0 + Z3 * Z / 24.0;
    const InputJacobian G = h * (I + Z / 2.0 + Z2 / 6.0 + Z3 / 24.0) * lw.B;
    for (int k = 0; k < 20; ++k) {
      const State x = s.state();
      const double u = s.uniform(0.17);
      StateJacobian Ad;
      InputJacobian Bd;
      const State xn = rk4_step(lw.m, x, u, h, StepForcing::none(), &Ad, &Bd);
      EXPECT_LT(scaled_error(xn, P * x + G * u, kScale), 1e-12) << "h " << h;
      EXPECT_LT((Ad - P).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff()) << "h " << h;
      EXPECT_LT((Bd - G).cwiseAbs().maxCoeff(), 1e-12 * G.cwiseAbs().maxCoeff()) << "h " << h;
      // A held acceleration w on [h'', alpha''] enters as the flap does: h Q(hA) E w.
      const Eigen::Vector2d w(s.uniform(1.0), s.uniform(300.0));  // [m/s^2, rad/s^2]
      State Ew = State::Zero();
      Ew[kHdot] = w[0];
      Ew[kAlphadot] = w[1];
      const State xw = rk4_step(lw.m, x, u, h, StepForcing::held(w));
      EXPECT_LT(
          scaled_error(xw, P * x + G * u + h * (I + Z / 2.0 + Z2 / 6.0 + Z3 / 24.0) * Ew, kScale),
          1e-12)
          << "h " << h << ", held acceleration";
    }
    // P is exp(hA) to within RK4's local error, (h |lambda|)^5 / 120 for the fastest mode.
    EXPECT_LT((P - Z.exp()).cwiseAbs().maxCoeff(), 1e-2 * std::pow(h * 60.0, 5)) << "h " << h;
  }
}

TEST(Rk4, ShootingMapIsSubstepsOfThePlantStep) {
  // The NMPC's n substeps and the plant's step are the same RK4, to the bit, on the full model.
  const WingModel m(paper_params());
  Sampler s;
  for (int ns : {1, 2, 5, 10}) {
    for (int k = 0; k < 200; ++k) {
      const State x = s.state();
      const double u = s.uniform(0.17);
      StateJacobian A;
      InputJacobian B;
      const State xa = rk4_steps(m, x, u, 0.01 / ns, ns, nullptr);
      EXPECT_TRUE(same_bits(xa, rk4_steps(m, x, u, 0.01 / ns, ns, nullptr, &A, &B)));
      State xc = x;
      for (int j = 0; j < ns; ++j) xc = rk4_step(m, xc, u, 0.0, 0.01 / ns, Gust{});
      EXPECT_TRUE(same_bits(xa, xc)) << ns << " substeps against the plant's step";
    }
  }
}

TEST(Rk4, ForcingsOfTheSameStepAgree) {
  const WingModel m(paper_params());
  Sampler s;
  const Gust g{4.0, 2.0, 0.0};
  const Eigen::Vector2d w(0.2, -30.0);
  for (int k = 0; k < 200; ++k) {
    const State x = s.state();
    const double u = s.uniform(0.17), t = k * 2e-3;
    // The plant's step is the gust's forcing over [t, t + dt].
    EXPECT_TRUE(same_bits(rk4_step(m, x, u, t, 1e-3, g),
                          rk4_step(m, x, u, 1e-3, StepForcing::of(g, t, 1e-3))));
    // Without has_accel the accelerations add nothing, not even a signed zero.
    StepForcing ignored = StepForcing::held(w);
    ignored.has_accel = false;
    EXPECT_TRUE(
        same_bits(rk4_step(m, x, u, 1e-3, ignored), rk4_step(m, x, u, 1e-3, StepForcing::none())));
  }
}

TEST(Rk4, SensitivitiesMatchCentralDifferences) {
  const WingModel m(paper_params());
  Sampler s;
  const Gust g{4.0, 2.0, 0.0};
  for (int k = 0; k < 20; ++k) {
    const State x = s.state();
    const double u = s.uniform(0.15), t = 0.05 + 0.02 * k;  // inside the gust
    // One plant step with the gust; a 10 ms shooting interval in 5 substeps with a held
    // acceleration, and without forcing.
    const StepForcing fg = StepForcing::of(g, t, 1e-3);
    const std::vector<StepForcing> fw(5,
                                      StepForcing::held(Eigen::Vector2d(0.5, -200.0 + 40.0 * k)));
    expect_jacobians_match([&](const State& y, double v, StateJacobian* A,
                               InputJacobian* B) { return rk4_step(m, y, v, 1e-3, fg, A, B); },
                           x, u, "one step with the gust");
    expect_jacobians_match(
        [&](const State& y, double v, StateJacobian* A, InputJacobian* B) {
          return rk4_steps(m, y, v, 2e-3, 5, fw.data(), A, B);
        },
        x, u, "5 substeps with a held acceleration");
    expect_jacobians_match(
        [&](const State& y, double v, StateJacobian* A, InputJacobian* B) {
          return rk4_steps(m, y, v, 2e-3, 5, nullptr, A, B);
        },
        x, u, "5 substeps, nominal");
  }
}

TEST(Rk4, StateIsTheSameWithOrWithoutSensitivities) {
  const WingModel m(paper_params());
  Sampler s;
  const Gust g{4.0, 2.0, 0.0};
  for (int k = 0; k < 200; ++k) {
    const State x = s.state();
    const double u = s.uniform(0.17);
    const StepForcing f = StepForcing::of(g, 1e-3 * k, 1e-3);
    StateJacobian A;
    InputJacobian B;
    EXPECT_TRUE(same_bits(rk4_step(m, x, u, 1e-3, f), rk4_step(m, x, u, 1e-3, f, &A, &B)));
    EXPECT_TRUE(same_bits(rk4_step(m, x, u, 1e-3, f), rk4_step(m, x, u, 1e-3, f, nullptr, &B)));
    EXPECT_TRUE(same_bits(rk4_steps(m, x, u, 2e-3, 5, nullptr),
                          rk4_steps(m, x, u, 2e-3, 5, nullptr, &A, nullptr)));
  }
}

}  // namespace
