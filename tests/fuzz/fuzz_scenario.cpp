// libFuzzer target over the scenario loader: the input is a scenario file. Loading it either
// succeeds or refuses it with a config::ConfigError (the error that names the file, the key and
// what was expected, exit code 2 in every program); anything else, an exception of another kind
// included, is a finding. A scenario names its parameter set: deploy/params/ (or a path).
#include <cstdint>

#include "fuzz_support.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gg_fuzz::init();
  const std::string path = gg_fuzz::write_input(data, size, "scenario.yaml");
  try {
    const gustguard::scenario::Scenario s = gustguard::scenario::load_scenario(path);
    static_cast<void>(s.samples());
  } catch (const gustguard::config::ConfigError&) {
  }
  return 0;
}
