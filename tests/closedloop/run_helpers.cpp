#include "run_helpers.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace gg_test {

TempDir::TempDir(const std::string& tag) {
  path_ = std::filesystem::temp_directory_path() / ("gg_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}
TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string source_path(const std::string& rel) {
  return std::string(GUSTGUARD_SOURCE_DIR) + "/" + rel;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SimRun run_sim(const std::string& scenario, const std::filesystem::path& out) {
  SimRun r;
  r.dir = out;
  const std::string cmd = std::string(GUSTGUARD_BINARY_DIR) + "/bin/gustguard-sim --scenario '" +
                          scenario + "' --out '" + out.string() + "' --log-level warn 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 1024> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (r.exit_code == 0) {
    r.summary = nlohmann::json::parse(read_file(out / "summary.json"));
    r.manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  }
  return r;
}

}  // namespace gg_test
