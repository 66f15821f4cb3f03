// libFuzzer target over the parameter-set loader: the input is a parameter file (as
// deploy/params/paper.yaml). Loading it succeeds or refuses it with a config::ConfigError;
// anything else is a finding. A loaded set builds the wing model, as every program does next.
#include <cstdint>

#include "fuzz_support.hpp"
#include "gustguard/config/reader.hpp"
#include "gustguard/model/params.hpp"
#include "gustguard/model/wing_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gg_fuzz::init();
  const std::string path = gg_fuzz::write_input(data, size, "params.yaml");
  try {
    const gustguard::model::Params p = gustguard::model::load_params(path);
    const gustguard::model::WingModel m(p);
    static_cast<void>(m.g_accel());
  } catch (const gustguard::config::ConfigError&) {
  }
  return 0;
}
