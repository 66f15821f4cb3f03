#pragma once
// What gustguard-rogue (rogue.cpp) writes: its attack list and the samples of its attacks, built
// without any DDS entity: a usable foreign plan, and each topic's valid bytes with the broken
// variants made from them.
#include <map>
#include <set>
#include <string>
#include <vector>

#include "raw_writer.hpp"

namespace gustguard::rogue {

constexpr double kFlapMin = -10.0 * M_PI / 180.0;  // [rad] the actuator's lower limit
constexpr long long kFarTick = 90000000000000LL;   // 9e13
constexpr long long kFarSeq = 900000000000000LL;   // 9e14

// The attacks of --attack LIST ("all" or a comma-separated list); throws std::invalid_argument
// naming one it does not know.
std::set<std::string> parse_attacks(const std::string& list);

// A plan that passes every check of the run's readers, every input at the flap's lower limit.
msg::Plan usable_plan(long long tick);

// Each topic's bytes (state, truth, plan, command, residue, bound, every status) with a header
// at seq, tick and sim_t, and for the topics with a bool (command, residue) the same bytes with
// that bool's byte set to 2 (empty when it cannot be found).
struct Payloads {
  std::map<std::string, Bytes> valid, bad_bool;
};
Payloads payloads(long long seq, long long tick, double sim_t);

}  // namespace gustguard::rogue
