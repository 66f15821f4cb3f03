// The one integrator (libs/model/rk4.hpp) against the four RK4s it replaced, to the bit, and its
// sensitivities against central differences.
//
// The `former` namespace holds the replaced code as it stood in libs/model (the plant's step),
// libs/nmpc (the shooting map with its Jacobians), libs/study (the prescient bound's step with
// sensitivities) and tests/unit/indi/wing_plant.hpp (a step with an added acceleration): the
// reference the unified functions must reproduce. The operation order is the same in every case,
// so every comparison is exact (bit patterns, not a tolerance).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"

using namespace gustguard::model;

namespace {
namespace former {

// libs/model/src/wing_model.cpp: the plant's step.
State plant_step(const WingModel& m, const State& x, double beta_c, double t, double dt,
                 const Gust& gust) {
  const double g0 = gust.velocity(t), g1 = gust.velocity(t + 0.5 * dt), g2 = gust.velocity(t + dt);
  const State k1 = m.derivative(x, beta_c, g0);
  const State k2 = m.derivative(x + 0.5 * dt * k1, beta_c, g1);
  const State k3 = m.derivative(x + 0.5 * dt * k2, beta_c, g1);
  const State k4 = m.derivative(x + dt * k3, beta_c, g2);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// libs/nmpc/src/ocp.cpp: Ocp::shoot_n, the shooting map of one interval of `step_s` in `ns`
// substeps on the nominal model, with its Jacobians.
void shoot_n(const WingModel& model_, double step_s, int ns, const State& x, double u, State* xn,
             StateJacobian* A, InputJacobian* B) {
  const double h = step_s / ns;
  State xs = x;
  StateJacobian Phi = StateJacobian::Identity();
  InputJacobian Gam = InputJacobian::Zero();
  const bool jac = (A != nullptr || B != nullptr);
  for (int s = 0; s < ns; ++s) {
    if (!jac) {
      const State k1 = model_.derivative(xs, u);
      const State k2 = model_.derivative(xs + 0.5 * h * k1, u);
      const State k3 = model_.derivative(xs + 0.5 * h * k2, u);
      const State k4 = model_.derivative(xs + h * k3, u);
      xs += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      continue;
    }
    StateJacobian A1, A2, A3, A4;
    InputJacobian B1, B2, B3, B4;
    const State k1 = model_.derivative(xs, u, 0.0, &A1, &B1);
    const State k2 = model_.derivative(xs + 0.5 * h * k1, u, 0.0, &A2, &B2);
    const State k3 = model_.derivative(xs + 0.5 * h * k2, u, 0.0, &A3, &B3);
    const State k4 = model_.derivative(xs + h * k3, u, 0.0, &A4, &B4);
    const StateJacobian I = StateJacobian::Identity();
    const StateJacobian K1x = A1;
    const StateJacobian K2x = A2 * (I + 0.5 * h * K1x);
    const StateJacobian K3x = A3 * (I + 0.5 * h * K2x);
    const StateJacobian K4x = A4 * (I + h * K3x);
    const InputJacobian K1u = B1;
    const InputJacobian K2u = A2 * (0.5 * h * K1u) + B2;
    const InputJacobian K3u = A3 * (0.5 * h * K2u) + B3;
    const InputJacobian K4u = A4 * (h * K3u) + B4;
    const StateJacobian Px = I + (h / 6.0) * (K1x + 2.0 * K2x + 2.0 * K3x + K4x);
    const InputJacobian Pu = (h / 6.0) * (K1u + 2.0 * K2u + 2.0 * K3u + K4u);
    xs += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    Gam = Px * Gam + Pu;
    Phi = Px * Phi;
  }
  *xn = xs;
  if (A != nullptr) *A = Phi;
  if (B != nullptr) *B = Gam;
}

// libs/study/src/prescient.cpp: one 1 ms step with the gust and the step's sensitivities.
State prescient_step(const WingModel& m_, const Gust& gust_, const State& x, double uj, double t,
                     double kDt, StateJacobian* Phi_out, InputJacobian* Gam_out) {
  const double g0 = gust_.velocity(t), g1 = gust_.velocity(t + 0.5 * kDt),
               g2 = gust_.velocity(t + kDt);
  StateJacobian A1, A2, A3, A4;
  InputJacobian B1, B2, B3, B4;
  const State k1 = m_.derivative(x, uj, g0, &A1, &B1);
  const State k2 = m_.derivative(x + 0.5 * kDt * k1, uj, g1, &A2, &B2);
  const State k3 = m_.derivative(x + 0.5 * kDt * k2, uj, g1, &A3, &B3);
  const State k4 = m_.derivative(x + kDt * k3, uj, g2, &A4, &B4);
  const StateJacobian I = StateJacobian::Identity();
  const StateJacobian K1 = A1, K2 = A2 * (I + 0.5 * kDt * K1), K3 = A3 * (I + 0.5 * kDt * K2),
                      K4 = A4 * (I + kDt * K3);
  const InputJacobian U1 = B1, U2 = A2 * (0.5 * kDt * U1) + B2, U3 = A3 * (0.5 * kDt * U2) + B3,
                      U4 = A4 * (kDt * U3) + B4;
  *Phi_out = I + (kDt / 6.0) * (K1 + 2 * K2 + 2 * K3 + K4);
  *Gam_out = (kDt / 6.0) * (U1 + 2 * U2 + 2 * U3 + U4);
  return x + (kDt / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
}

// tests/unit/indi/wing_plant.hpp: a step with d(t) added to [h'', alpha''].
State disturbed_step(const WingModel& model_, const std::function<Eigen::Vector2d(double)>& d_,
                     State x_, double t_, double beta_c, double dt) {
  const auto f = [&](const State& x, double t) {
    State dx = model_.derivative(x, beta_c, 0.0);
    const Eigen::Vector2d d = d_(t);
    dx[kHdot] += d[0];
    dx[kAlphadot] += d[1];
    return dx;
  };
  const State k1 = f(x_, t_);
  const State k2 = f(x_ + 0.5 * dt * k1, t_ + 0.5 * dt);
  const State k3 = f(x_ + 0.5 * dt * k2, t_ + 0.5 * dt);
  const State k4 = f(x_ + dt * k3, t_ + dt);
  x_ += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  return x_;
}

}  // namespace former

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

const Params& paper() {
  static const Params p = load_params("paper");
  return p;
}

TEST(rk4, plant_step_is_the_former_to_the_bit) {
  const WingModel m(paper());
  Sampler s;
  for (const Gust g : {Gust{0.0, 2.0, 0.0}, Gust{4.0, 2.0, 0.0}, Gust{6.0, 5.0, 0.1}}) {
    for (int k = 0; k < 2000; ++k) {
      const State x = s.state();
      const double u = s.uniform(0.17), t = (k % 700) * 1e-3;
      EXPECT_TRUE(same_bits(rk4_step(m, x, u, t, 1e-3, g), former::plant_step(m, x, u, t, 1e-3, g)))
          << "G " << g.amplitude_mps << " t " << t;
    }
  }
  // A whole open-loop G = 4 m/s run, 5 s at 1 ms, stays identical step after step.
  const Gust g{4.0, 2.0, 0.0};
  State a = State::Zero(), b = State::Zero();
  for (int k = 0; k < 5000; ++k) {
    a = rk4_step(m, a, 0.0, k * 1e-3, 1e-3, g);
    b = former::plant_step(m, b, 0.0, k * 1e-3, 1e-3, g);
    ASSERT_TRUE(same_bits(a, b)) << "step " << k;
  }
}

TEST(rk4, shooting_map_is_the_former_to_the_bit) {
  const WingModel m(paper());
  Sampler s;
  for (int ns : {1, 2, 5, 10}) {
    for (int k = 0; k < 500; ++k) {
      const State x = s.state();
      const double u = s.uniform(0.17);
      State xa, xb;
      StateJacobian Aa, Ab;
      InputJacobian Ba, Bb;
      xa = rk4_steps(m, x, u, 0.01 / ns, ns, nullptr);
      former::shoot_n(m, 0.01, ns, x, u, &xb, nullptr, nullptr);
      EXPECT_TRUE(same_bits(xa, xb)) << ns << " substeps, state only";
      xa = rk4_steps(m, x, u, 0.01 / ns, ns, nullptr, &Aa, &Ba);
      former::shoot_n(m, 0.01, ns, x, u, &xb, &Ab, &Bb);
      EXPECT_TRUE(same_bits(xa, xb)) << ns << " substeps, state with Jacobians";
      EXPECT_TRUE(same_bits(Aa, Ab)) << ns << " substeps, A";
      EXPECT_TRUE(same_bits(Ba, Bb)) << ns << " substeps, B";
      // The test helper of tests/unit/nmpc (substeps of the plant's step with no gust).
      State xc = x;
      for (int j = 0; j < ns; ++j) xc = former::plant_step(m, xc, u, 0.0, 0.01 / ns, Gust{});
      EXPECT_TRUE(same_bits(xa, xc)) << ns << " substeps against the plant's step";
    }
  }
}

TEST(rk4, prescient_step_with_sensitivities_is_the_former_to_the_bit) {
  const WingModel m(paper());
  const Gust g{4.0, 2.0, 0.0};
  Sampler s;
  // Along a trajectory under a random flap history, through the gust and after it.
  State xa = State::Zero(), xb = State::Zero();
  for (int k = 0; k < 1000; ++k) {
    const double u = s.uniform(0.17), t = k * 1e-3;
    StateJacobian Pa, Pb;
    InputJacobian Ga, Gb;
    xa = rk4_step(m, xa, u, 1e-3, StepForcing::of(g, t, 1e-3), &Pa, &Ga);
    xb = former::prescient_step(m, g, xb, u, t, 1e-3, &Pb, &Gb);
    ASSERT_TRUE(same_bits(xa, xb)) << "step " << k;
    ASSERT_TRUE(same_bits(Pa, Pb)) << "step " << k;
    ASSERT_TRUE(same_bits(Ga, Gb)) << "step " << k;
    // Without sensitivities the state is the same (the prescient bound uses both paths).
    ASSERT_TRUE(same_bits(rk4_step(m, xb, u, t + 1e-3, 1e-3, g),
                          former::plant_step(m, xb, u, t + 1e-3, 1e-3, g)));
  }
}

TEST(rk4, added_acceleration_is_the_former_test_plant_to_the_bit) {
  const WingModel m(paper());
  Sampler s;
  const std::function<Eigen::Vector2d(double)> d = [](double t) {
    return Eigen::Vector2d(0.3 * std::sin(9.0 * t), 40.0 * std::cos(13.0 * t) + (t > 0.2 ? 25 : 0));
  };
  for (int k = 0; k < 2000; ++k) {
    const State x = s.state();
    const double u = s.uniform(0.17), t = k * 1e-3, dt = 1e-3;
    StepForcing f;
    f.accel = {d(t), d(t + 0.5 * dt), d(t + dt)};
    f.has_accel = true;
    EXPECT_TRUE(same_bits(rk4_step(m, x, u, dt, f), former::disturbed_step(m, d, x, t, u, dt)));
  }
  // A held acceleration equals the same constant d(t); has_accel = false ignores the values.
  const Eigen::Vector2d w(0.2, -30.0);
  const State x = s.state();
  EXPECT_TRUE(same_bits(rk4_step(m, x, 0.05, 1e-3, StepForcing::held(w)),
                        former::disturbed_step(
                            m, [&](double) { return w; }, x, 0.0, 0.05, 1e-3)));
  StepForcing ignored = StepForcing::held(w);
  ignored.has_accel = false;
  EXPECT_TRUE(same_bits(rk4_step(m, x, 0.05, 1e-3, ignored),
                        former::plant_step(m, x, 0.05, 0.0, 1e-3, Gust{})));
}

// Central differences of the state map in each state and in the input, with the steps and the
// relative tolerance (floored for structurally tiny entries) of the model's own Jacobian test.
using StepMap = std::function<State(const State&, double, StateJacobian*, InputJacobian*)>;
void check_sensitivities(const StepMap& F, const State& x, double u, const char* what) {
  StateJacobian A;
  InputJacobian B;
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

TEST(rk4, sensitivities_match_central_differences) {
  const WingModel m(paper());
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
    check_sensitivities([&](const State& y, double v, StateJacobian* A,
                            InputJacobian* B) { return rk4_step(m, y, v, 1e-3, fg, A, B); },
                        x, u, "one step with the gust");
    check_sensitivities(
        [&](const State& y, double v, StateJacobian* A, InputJacobian* B) {
          return rk4_steps(m, y, v, 2e-3, 5, fw.data(), A, B);
        },
        x, u, "5 substeps with a held acceleration");
    check_sensitivities(
        [&](const State& y, double v, StateJacobian* A, InputJacobian* B) {
          return rk4_steps(m, y, v, 2e-3, 5, nullptr, A, B);
        },
        x, u, "5 substeps, nominal");
  }
}

TEST(rk4, state_is_the_same_with_or_without_sensitivities) {
  const WingModel m(paper());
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
