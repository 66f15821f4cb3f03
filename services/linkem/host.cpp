#include "host.hpp"

#include <fcntl.h>
#include <linux/ethtool.h>
#include <linux/sockios.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace gustguard::linkem {

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {
// "loopback" for a loopback device, else the driver's name from ethtool ("?" if it has none).
std::string driver_of(const std::string& dev) {
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) return "?";
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, dev.c_str(), IFNAMSIZ - 1);
  std::string d = "?";
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_LOOPBACK)) {
    d = "loopback";
  } else {
    ethtool_drvinfo info{};
    info.cmd = ETHTOOL_GDRVINFO;
    ifr.ifr_data = reinterpret_cast<char*>(&info);
    if (::ioctl(s, SIOCETHTOOL, &ifr) == 0) d = info.driver;
  }
  ::close(s);
  return d;
}
}  // namespace

void enter_netns(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
    throw std::runtime_error("--netns '" + name + "': expected the name of a namespace (ip netns)");
  const std::string path = "/run/netns/" + name;
  struct stat ns {
  }, init{};
  if (::stat(path.c_str(), &ns) != 0)
    throw std::runtime_error("--netns " + name + ": no network namespace " + path +
                             " (ip netns add " + name + ")");
  // The machine's own namespace is that of pid 1 (when we may look at it); besides, it holds the
  // machine's interfaces, which the check after setns() refuses.
  if (::stat("/proc/1/ns/net", &init) == 0 && ns.st_ino == init.st_ino && ns.st_dev == init.st_dev)
    throw std::runtime_error("--netns " + name +
                             ": is the machine's own network namespace; refusing to touch it");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) {
    const std::string e = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot enter network namespace " + name + ": " + e + " (needs root)");
  }
  ::close(fd);
  // Only loopback and veths: a namespace made for the emulation, not one with real interfaces.
  struct if_nameindex* ifs = ::if_nameindex();
  std::string foreign;
  for (struct if_nameindex* i = ifs; i != nullptr && i->if_index != 0; ++i) {
    const std::string d = driver_of(i->if_name);
    if (d != "veth" && d != "loopback") foreign += std::string(i->if_name) + " (" + d + ") ";
  }
  if (ifs != nullptr) ::if_freenameindex(ifs);
  if (!foreign.empty())
    throw std::runtime_error("--netns " + name + " holds " + foreign +
                             "besides loopback and veths: it looks like a real host's namespace; "
                             "refusing to touch it");
}

void check_veth(const std::string& dev) {
  if (dev.empty() || dev.size() >= IFNAMSIZ)
    throw std::runtime_error("--dev '" + dev + "': expected an interface name");
  if (::if_nametoindex(dev.c_str()) == 0)
    throw std::runtime_error("--dev " + dev + ": no such device in the namespace");
  const std::string d = driver_of(dev);
  if (d != "veth")
    throw std::runtime_error("--dev " + dev + ": not a veth device (driver '" + d +
                             "'); the emulator only works on the veth between two namespaces");
}

int run_command(const std::vector<std::string>& argv, std::string* out) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return 127;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return 127;
  }
  if (pid == 0) {
    sigset_t all;
    sigemptyset(&all);
    ::sigprocmask(SIG_SETMASK, &all, nullptr);  // the emulator blocks them for its signalfd
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execvp(a[0], a.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (out != nullptr) *out = text;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 127;
}

bool have_command(const std::string& exe) {
  return run_command({"sh", "-c", "command -v " + exe}) == 0;
}

}  // namespace gustguard::linkem
