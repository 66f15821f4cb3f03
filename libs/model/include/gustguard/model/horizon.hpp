#pragma once
// The longest prediction horizon, here below the scenario and the NMPC: the scenario's loader
// refuses a longer controller.horizon_steps, the NMPC sizes its plan by it.

namespace gustguard::model {

// [steps] N must not exceed this: the plan sample holds this many (idl/gustguard_topics.idl).
inline constexpr int kMaxHorizon = 32;

}  // namespace gustguard::model
