#pragma once
// Shared by the libFuzzer targets (tests/fuzz/CMakeLists.txt): the envelope of the headline
// scenario, an input written to a file of its own (the loaders read files), quiet logging.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gustguard/dds/admission/envelope.hpp"

namespace gg_fuzz {

// Logging off (a rejection logs) and the parameter sets from the source tree; once per process.
void init();
// The envelope the sample targets validate against: deploy/scenarios/indi_robust_nmpc_online_g4.
const gustguard::dds::Envelope& envelope();
// Writes the input to `name` in a directory of this process (removed at exit); returns the path.
std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name);

}  // namespace gg_fuzz
