#pragma once
// The lockstep criterion of the system and security tests: a distributed run's trajectory.csv
// against gustguard-sim's on the same scenario.
#include <filesystem>
#include <string>

namespace gg_system {

constexpr double kAlphaTolerance = 1e-9;  // [rad]

// The same samples and columns, every cell equal (NaN where the reference has NaN) except
// solve_ms (a wall time), max |dalpha| <= kAlphaTolerance; the first cell that differs is named.
// Prints "[ what ] max |dalpha| = ..." on success.
void expect_same_trajectory(const std::filesystem::path& ref_csv,
                            const std::filesystem::path& got_csv,
                            const std::string& what = "lockstep");

}  // namespace gg_system
