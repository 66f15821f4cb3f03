// The bound monitor's stage: the window over ticks, the initial value, invalid residues.
#include <gtest/gtest.h>

#include <cmath>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"

using namespace gustguard;

TEST(BoundStage, GivesTheInitialValueThenTheWindowSupremumOfValidResidues) {
  scenario::Scenario s;
  s.controller.scheme = "indi_robust_nmpc";
  s.controller.wbar_online = true;
  s.bound.initial_wbar = 1200.0;
  auto b = scheme::make_bound_stage(s);
  EXPECT_EQ(b->initial(), 1200.0);
  scheme::ResidueSample r;
  r.tick = 0;
  r.valid = false;
  r.w_res_alpha = 9999.0;  // not yet valid: must not enter
  EXPECT_EQ(b->on_residue(r).wbar, 1200.0);
  r.valid = true;
  r.tick = 1;
  r.w_res_alpha = -220.0;  // the magnitude counts
  scheme::BoundSample out = b->on_residue(r);
  EXPECT_EQ(out.wbar, 220.0);
  EXPECT_EQ(out.window_fill, 1);
  // 0.15 s at 100 Hz: 15 ticks. Smaller residues after it: the 220 holds for ticks 1..15.
  for (long k = 2; k <= 16; ++k) {
    r.tick = k;
    r.w_res_alpha = 10.0;
    out = b->on_residue(r);
    EXPECT_EQ(out.wbar, k <= 15 ? 220.0 : 10.0) << k;
  }
  EXPECT_EQ(out.window_fill, 15);
  r.w_res_alpha = std::nan("");
  r.tick = 17;
  EXPECT_EQ(b->on_residue(r).wbar, 10.0);  // a NaN never becomes the bound
}
