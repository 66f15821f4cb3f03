// The online model correction (libs/indi model_correction): from the disturbance a plant with a
// softer spring and a weaker flap shows against the model, it recovers both errors.
#include <gtest/gtest.h>

#include <cmath>

#include "gustguard/indi/model_correction.hpp"
#include "gustguard/model/gust.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/rk4.hpp"
#include "gustguard/model/wing_model.hpp"
#include "paper_params.hpp"

namespace gm = gustguard::model;
using gustguard::indi::ModelCorrection;

namespace {

// The plant flies a flap sine from a pitched start at 1 kHz; every 10 ms the correction gets
// the state and the exact disturbance against the model (no gust: all of it is model error).
ModelCorrection identify(double spring, double flap, double seconds) {
  const gm::Params& model = gustguard::test::paper_params();
  gm::Params plant = model;
  plant.k_a[0] *= spring;
  plant.c_mb *= flap;
  plant.c_lb *= flap;
  const gm::WingModel wp(plant), wm(model);
  ModelCorrection mc(model, 0.01, 1.0);
  gm::State x = gm::State::Zero();
  x[gm::kAlpha] = 0.05;
  const gm::Gust none{0.0, 1.0, 0.0};
  for (long k = 0; k < std::lround(seconds / 0.001); ++k) {
    const double t = 0.001 * static_cast<double>(k);
    const double u = 0.1 * std::sin(2.0 * M_PI * 2.3 * t);
    if (k % 10 == 0) {
      const Eigen::Vector2d w = wp.accel(x, 0.0) - wm.f_accel(x) - wm.g_accel() * x[gm::kBeta];
      mc.update(x, w);
    }
    x = gm::rk4_step(wp, x, u, t, 0.001, none);
  }
  return mc;
}

}  // namespace

TEST(ModelCorrection, RecoversASofterSpringAndAWeakerFlap) {
  const ModelCorrection mc = identify(0.8, 0.5, 3.0);
  EXPECT_NEAR(mc.stiffness_error(), -0.2, 1e-3);
  EXPECT_NEAR(mc.effectiveness_error(), -0.5, 1e-3);
  const gm::Params p = mc.corrected();
  EXPECT_NEAR(p.k_a[0], 0.8 * 2.82, 3e-3);
  EXPECT_NEAR(p.c_mb, 0.5 * -0.635, 1e-3);
  EXPECT_EQ(mc.updates(), 300);
}

TEST(ModelCorrection, AStiffSpringAndAStrongFlapToo) {
  const ModelCorrection mc = identify(1.15, 1.4, 3.0);
  EXPECT_NEAR(mc.stiffness_error(), 0.15, 1e-3);
  EXPECT_NEAR(mc.effectiveness_error(), 0.4, 1e-3);
}

TEST(ModelCorrection, AMatchedPlantLeavesTheModelAsItIs) {
  const ModelCorrection mc = identify(1.0, 1.0, 3.0);
  EXPECT_NEAR(mc.stiffness_error(), 0.0, 1e-9);
  EXPECT_NEAR(mc.effectiveness_error(), 0.0, 1e-9);
}

TEST(ModelCorrection, AWingAtRestNeitherMovesNorWindsUpTheEstimate) {
  ModelCorrection mc(gustguard::test::paper_params(), 0.01, 0.5);
  for (int k = 0; k < 100000; ++k) mc.update(gm::State::Zero(), Eigen::Vector2d::Zero());
  EXPECT_EQ(mc.stiffness_error(), 0.0);
  // After 1000 s without excitation one disturbed sample moves the estimate only within range.
  gm::State x = gm::State::Zero();
  x[gm::kAlpha] = 0.1;
  mc.update(x, Eigen::Vector2d(1e6, 1e6));
  EXPECT_GE(mc.stiffness_error(), ModelCorrection::kStiffnessRange[0]);
  EXPECT_LE(mc.stiffness_error(), ModelCorrection::kStiffnessRange[1]);
  mc.update(x, Eigen::Vector2d(NAN, 0.0));  // a non-finite estimate is ignored
  EXPECT_TRUE(std::isfinite(mc.stiffness_error()));
}
