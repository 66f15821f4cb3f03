#pragma once
// The rows the suites' summaries share: one scheme's result against the open loop, the tightened
// bounds of a wbar, the prescient bound. Internal to libs/study.
#include <nlohmann/json.hpp>

#include "gustguard/scenario/scenario.hpp"
#include "gustguard/study/prescient.hpp"

namespace gustguard::study::detail {

// Peaks, reductions against the open loop `ol`, LCO amplitude, time above 20 deg, and the
// scheme's own figures where its summary has them (solver, residue, online bound, slack).
nlohmann::json scheme_row(const nlohmann::json& summary, const nlohmann::json& ol);

// eq. 21 with the margin: the tightened bound at steps 1..N, and how many steps fall into an
// infeasible set (B_a(i) >= the nominal limit: without the margin the interval would be empty).
nlohmann::json tightening_table(double wbar, const scenario::Scenario& s);

// The prescient bound as a row: its peak (pitch in deg or plunge in m) and reduction against
// the open-loop peak ol_peak, how it was found, its flap history.
nlohmann::json prescient_json(const PrescientResult& r, double ol_peak, bool pitch);

}  // namespace gustguard::study::detail
