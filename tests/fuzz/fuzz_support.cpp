#include "fuzz_support.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "gustguard/scenario/scenario.hpp"

namespace gg_fuzz {

namespace {
std::string& dir() {
  static std::string d;
  return d;
}
void remove_dir() {
  std::error_code ec;
  if (!dir().empty()) std::filesystem::remove_all(dir(), ec);
}
}  // namespace

void init() {
  static bool done = false;
  if (done) return;
  done = true;
  spdlog::set_level(spdlog::level::off);
  setenv("GUSTGUARD_PARAMS_DIR", GUSTGUARD_SOURCE_DIR "/deploy/params", 1);
  std::string t = (std::filesystem::temp_directory_path() / "gg-fuzz-XXXXXX").string();
  if (mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp " + t);
  dir() = t;
  std::atexit(remove_dir);
}

const gustguard::dds::Envelope& envelope() {
  static const gustguard::dds::Envelope e =
      gustguard::dds::envelope_of(gustguard::scenario::load_scenario(
          GUSTGUARD_SOURCE_DIR "/deploy/scenarios/indi_robust_nmpc_online_g4.yaml"));
  return e;
}

std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::string path = dir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::fclose(f);
    throw std::runtime_error("cannot write " + path);
  }
  std::fclose(f);
  return path;
}

}  // namespace gg_fuzz
