#pragma once
// Where a program finds the project's data (parameter sets, scenarios, reference figures, tools):
// never through the source tree it was built from, so that a prefix can be installed on a host
// without a checkout and moved after installation (docs/architecture.md, "Several hosts").
#include <string>

namespace gustguard::config {

// The directory of this process's executable (/proc/self/exe, symlinks resolved).
std::string executable_dir();

// The data directory `sub` (e.g. "params", "scenarios", "reference", "tools"):
//   1. $env_var, when set and not empty (an explicit choice wins, e.g. a test's own files);
//   2. <executable_dir()>/../share/gustguard/<sub>: an installed prefix (P/bin/X and
//      P/share/gustguard/) and a build tree alike (build/bin/X, build/tests/X and the
//      build/share/gustguard/ the build writes).
// Throws ConfigError naming the variable and the directory looked for when neither exists.
std::string data_dir(const std::string& sub, const char* env_var);

}  // namespace gustguard::config
