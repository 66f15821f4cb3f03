#pragma once
// Conversions between the generated topic types and the library types; a sample reaches them
// only once it passed validation (validation.hpp).
#include <string>

#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard_topics.h"

namespace gustguard::dds {

model::State to_state(const msg::State& m);
void from_state(const model::State& x, msg::State* m);

nmpc::Plan to_plan(const msg::Plan& m);
void from_plan(const nmpc::Plan& p, msg::Plan* m);  // header filled by the caller (stamp)

scheme::CommandSample to_command(const msg::Command& m);
void from_command(const scheme::CommandSample& c, msg::Command* m);

scheme::ResidueSample to_residue(const msg::Residue& m);
void from_residue(const scheme::ResidueSample& r, msg::Residue* m);

scheme::EstimateSample to_estimate(const msg::Estimate& m);
void from_estimate(const scheme::EstimateSample& e, msg::Estimate* m);

// A gust sensor's report (header: the sample the sensor stepped to, filled by the caller).
model::GustMeasurement to_gust_report(const msg::GustReport& m);
void from_gust_report(const model::GustMeasurement& g, msg::GustReport* m);

scheme::BoundSample to_bound(const msg::Bound& m);
void from_bound(const scheme::BoundSample& b, msg::Bound* m);

}  // namespace gustguard::dds
