#include "gustguard/config/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "gustguard/config/reader.hpp"

namespace gustguard::config {

std::string executable_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::string();
  return exe.parent_path().string();
}

std::string data_dir(const std::string& sub, const char* env_var) {
  if (const char* env = std::getenv(env_var); env != nullptr && *env != '\0') return env;
  const std::string exe_dir = executable_dir();
  // Lexically normalised: P/bin/../share/gustguard/params is P/share/gustguard/params.
  const std::filesystem::path dir =
      (std::filesystem::path(exe_dir) / ".." / "share" / "gustguard" / sub).lexically_normal();
  std::error_code ec;
  if (!exe_dir.empty() && std::filesystem::is_directory(dir, ec)) return dir.string();
  throw ConfigError(exe_dir.empty() ? std::string("/proc/self/exe") : dir.string(), env_var, 0,
                    "expected the data directory " + sub + " (" + std::string(env_var) +
                        " is not set, and there is no share/gustguard/" + sub +
                        " next to the executable's bin/: an installed prefix has "
                        "P/share/gustguard, a build tree build/share/gustguard)");
}

}  // namespace gustguard::config
