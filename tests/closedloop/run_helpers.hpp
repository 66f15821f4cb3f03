#pragma once
// Runs build/bin/gustguard-sim as a user would, in a fresh temporary directory per test.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace gg_test {

struct SimRun {
  int exit_code = -1;
  std::string output;                // stdout and stderr
  std::filesystem::path dir;         // the run directory
  nlohmann::json summary, manifest;  // parsed when the run succeeded
};

// A temporary directory removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string source_path(const std::string& rel);  // path inside the source tree
SimRun run_sim(const std::string& scenario, const std::filesystem::path& out);
std::string read_file(const std::filesystem::path& p);

}  // namespace gg_test
