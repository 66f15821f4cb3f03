#include "gustguard/study/pool.hpp"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace gustguard::study {
namespace {

nlohmann::json run_one(const Job& job) {
  try {
    return job.run();
  } catch (const std::exception& e) {
    return {{"error", std::string(job.label) + ": " + e.what()}};
  }
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  size_t job = 0;
  std::string out;
};

}  // namespace

int default_workers() {
  if (const char* env = std::getenv("GUSTGUARD_WORKERS")) {
    const int n = std::atoi(env);
    if (n >= 1) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

std::vector<nlohmann::json> run_jobs(
    const std::vector<Job>& jobs, int workers,
    const std::function<void(int, int, const std::string&)>& progress) {
  std::vector<nlohmann::json> results(jobs.size());
  const int total = static_cast<int>(jobs.size());
  if (workers <= 1) {
    for (size_t i = 0; i < jobs.size(); ++i) {
      results[i] = run_one(jobs[i]);
      if (progress) progress(static_cast<int>(i + 1), total, jobs[i].label);
    }
    return results;
  }
  std::vector<Worker> active;
  size_t next = 0;
  int done = 0;
  while (next < jobs.size() || !active.empty()) {
    while (next < jobs.size() && static_cast<int>(active.size()) < workers) {
      int fds[2];
      if (pipe(fds) != 0) {
        results[next] = {{"error", std::string("pipe: ") + std::strerror(errno)}};
        ++next;
        continue;
      }
      const pid_t pid = fork();
      if (pid == 0) {
        close(fds[0]);
        const std::string s = run_one(jobs[next]).dump();
        size_t off = 0;
        while (off < s.size()) {
          const ssize_t w = write(fds[1], s.data() + off, s.size() - off);
          if (w <= 0) {
            if (errno == EINTR) continue;
            break;
          }
          off += static_cast<size_t>(w);
        }
        close(fds[1]);
        _exit(0);
      }
      close(fds[1]);
      if (pid < 0) {
        close(fds[0]);
        results[next] = {{"error", std::string("fork: ") + std::strerror(errno)}};
        ++next;
        continue;
      }
      active.push_back({pid, fds[0], next, {}});
      ++next;
    }
    // Read whatever the workers have written; a worker is finished at end of file.
    std::vector<pollfd> pfds;
    for (const Worker& w : active) pfds.push_back({w.fd, POLLIN, 0});
    if (poll(pfds.data(), pfds.size(), 1000) < 0 && errno != EINTR) break;
    for (size_t i = 0; i < active.size();) {
      Worker& w = active[i];
      bool finished = false;
      if (pfds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buf[65536];
        const ssize_t r = read(w.fd, buf, sizeof buf);
        if (r > 0) {
          w.out.append(buf, static_cast<size_t>(r));
        } else if (r == 0 || errno != EINTR) {
          finished = true;
        }
      }
      if (!finished) {
        ++i;
        continue;
      }
      close(w.fd);
      int status = 0;
      waitpid(w.pid, &status, 0);
      try {
        results[w.job] = nlohmann::json::parse(w.out);
      } catch (const std::exception&) {
        results[w.job] = {{"error", jobs[w.job].label + ": worker process died (status " +
                                        std::to_string(status) + ")"}};
      }
      ++done;
      if (progress) progress(done, total, jobs[w.job].label);
      active.erase(active.begin() + static_cast<long>(i));
      pfds.erase(pfds.begin() + static_cast<long>(i));
    }
  }
  return results;
}

}  // namespace gustguard::study
