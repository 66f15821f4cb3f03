#pragma once
// Runs independent jobs in forked worker processes, so that a sweep uses both cores. Processes,
// not threads: Ipopt 3.11 with Debian's sequential MUMPS keeps global state and is not safe to
// run in two threads of one process. Each job returns JSON; the results come back in job order.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gustguard::study {

struct Job {
  std::string label;  // for progress lines
  std::function<nlohmann::json()> run;
};

// workers <= 1 runs the jobs in this process, in order. A job that throws, or whose process
// dies, yields {"error": "..."} in its place; the others go on. `progress(done, total, label)`
// is called in this process after each job.
std::vector<nlohmann::json> run_jobs(
    const std::vector<Job>& jobs, int workers,
    const std::function<void(int done, int total, const std::string& label)>& progress = {});

// Workers to use by default: the machine's cores (GUSTGUARD_WORKERS overrides).
int default_workers();

}  // namespace gustguard::study
