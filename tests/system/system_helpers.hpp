#pragma once
// Helpers for the system tests: a DDS domain of the test's own, child processes that are always
// stopped, scenario files written for the test, trajectories read back.
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace gg_system {

namespace fs = std::filesystem;

std::string bin(const std::string& exe);          // build/bin/<exe>
std::string source_path(const std::string& rel);  // inside the source tree
bool have(const std::string& exe);

// The domain of one test: `slot` (0..39) is fixed per test file or case; the block (of four,
// 20..179) comes from the build directory, so two build trees running their tests at once do not
// share one. A domain some participant listens on is skipped, and the one returned is reserved
// for this process (a flock held until it exits), so cases of one slot that ctest runs side by
// side take different blocks. Sets FASTRTPS_DEFAULT_PROFILES_FILE to deploy/qos/loopback.xml
// (loopback only).
int test_domain(int slot);
// 32 fresh hex digits: a run key for launchers that must share one (docs/security.md).
std::string fresh_run_key();

class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Runs a shell command to the end; returns its exit code, output in *out.
int run(const std::string& cmd, std::string* out = nullptr);

// A child process (argv, output to a file) killed (SIGTERM, then SIGKILL) if still alive when
// the object dies.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& log);
  ~Child();
  pid_t pid() const { return pid_; }
  // Waits up to timeout_s; returns the exit code (128+signal if killed), or -1 if still running.
  int wait(double timeout_s);
  void signal(int sig);

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

// A scenario file: the base scenario with `controller` overrides and a duration.
fs::path write_scenario(const fs::path& dir, const std::string& name, const std::string& scheme,
                        double duration_s, const std::string& extra_controller_yaml = "");

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<double> column(const std::string& name) const;
};
Csv read_csv(const fs::path& p);
nlohmann::json read_json(const fs::path& p);
std::string read_file(const fs::path& p);

// Fast DDS files in /dev/shm that no live process maps: the port files of `domain`
// (fastrtps_port<7400 + 250 d + 0..249>, attributable to this test whatever ran beside it) and,
// if `before` is given, any other new one (participant segments; only meaningful when no other
// test kills processes at the same time).
std::vector<std::string> orphan_shm_files(int domain,
                                          const std::vector<std::string>* before = nullptr);
// Removes the orphaned port files of `domain` (a test cleans what its processes left).
void remove_orphan_port_files(int domain);
std::vector<std::string> shm_files();
// Names of the /dev/shm files some live process maps or holds open.
std::set<std::string> shm_files_in_use();

}  // namespace gg_system
