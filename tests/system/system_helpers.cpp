#include "system_helpers.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace gg_system {

std::string bin(const std::string& exe) {
  return std::string(GUSTGUARD_BINARY_DIR) + "/bin/" + exe;
}
std::string source_path(const std::string& rel) {
  return std::string(GUSTGUARD_SOURCE_DIR) + "/" + rel;
}
bool have(const std::string& exe) { return access(bin(exe).c_str(), X_OK) == 0; }

namespace {
// A domain is in use when some participant listens on it: participant i binds its metatraffic
// and user unicast ports 7400 + 250 d + 10 + 2i and + 11 + 2i (RTPS port mapping) together. Any
// single port of the range may be a stranger's ephemeral socket (Fast DDS's own sending sockets
// are bound to port 0 and land anywhere in 32768..60999, which domains 102 and up overlap), so
// only both ports of one participant count. launch.sh's domain_in_use() applies the same rule.
bool ports_in_use(int domain) {
  const int base = 7400 + 250 * domain;
  std::string out;
  run("ss -Huan 2>/dev/null", &out);
  std::istringstream in(out);
  std::set<int> bound;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string f, local;
    for (int i = 0; i < 4 && ls >> f; ++i) local = f;
    const auto c = local.rfind(':');
    if (c == std::string::npos) continue;
    const int port = std::atoi(local.c_str() + c + 1);
    if (port >= base && port < base + 250) bound.insert(port);
  }
  for (int p = base + 10; p + 1 < base + 250; p += 2)
    if (bound.count(p) && bound.count(p + 1)) return true;
  return false;
}

// The domains this process has reserved, by domain: an open file description holding an
// exclusive flock on /tmp/gustguard-test-domain-<d>.lock until the process ends. Two tests that
// pick the same free domain at the same instant (ctest -j runs the cases of one slot side by
// side) thus never both take it.
std::map<int, int>& reserved() {
  static std::map<int, int> fds;
  return fds;
}
bool reserve(int domain) {
  if (reserved().count(domain)) return true;
  const std::string lock = "/tmp/gustguard-test-domain-" + std::to_string(domain) + ".lock";
  const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  reserved()[domain] = fd;
  return true;
}
}  // namespace

int test_domain(int slot) {
  constexpr int kSlots = 40;  // per block; four blocks: domains 20..179
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", source_path("deploy/qos/loopback.xml").c_str(), 1);
  const size_t h = std::hash<std::string>{}(GUSTGUARD_BINARY_DIR);
  if (slot < 0 || slot >= kSlots) throw std::invalid_argument("test_domain: slot outside 0..39");
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int d = 20 + kSlots * static_cast<int>((h + attempt) % 4) + slot;
    if (reserved().count(d) && !ports_in_use(d)) return d;  // this process's own, again
    if (!reserved().count(d) && !ports_in_use(d) && reserve(d)) return d;
  }
  throw std::runtime_error("no free domain for slot " + std::to_string(slot));
}

std::string fresh_run_key() {
  std::random_device rd;
  std::string k;
  for (int i = 0; i < 32; ++i) k += "0123456789abcdef"[rd() % 16];
  return k;
}

TempDir::TempDir(const std::string& tag) {
  std::string t = (fs::temp_directory_path() / ("gg-system-" + tag + "-XXXXXX")).string();
  if (mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp");
  path_ = t;
}
TempDir::~TempDir() {
  if (std::getenv("GG_KEEP_TEST_DIRS") == nullptr) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

int run(const std::string& cmd, std::string* out) {
  std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 4096> buf{};
  std::string s;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) s.append(buf.data(), n);
  const int st = pclose(p);
  if (out != nullptr) *out = s;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

Child::Child(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    // A test that dies (a sanitizer report, an abort) takes what it started with it.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    std::FILE* f = std::fopen(log.c_str(), "w");
    if (f != nullptr) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
}

Child::~Child() {
  if (pid_ > 0 && status_ < 0) {
    ::kill(pid_, SIGTERM);
    if (wait(5.0) < 0) {
      ::kill(pid_, SIGKILL);
      wait(5.0);
    }
  }
}

int Child::wait(double timeout_s) {
  if (status_ >= 0) return status_;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return status_;
    }
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void Child::signal(int sig) {
  if (pid_ > 0 && status_ < 0) ::kill(pid_, sig);
}

fs::path write_scenario(const fs::path& dir, const std::string& name, const std::string& scheme,
                        double duration_s, const std::string& extra_controller_yaml) {
  const fs::path p = dir / (name + ".yaml");
  std::ofstream o(p);
  o << "description: system test " << name << "\n"
    << "duration_s: " << duration_s << "\n"
    << "gust:\n  amplitude_mps: 4\n  frequency_hz: 2.0\n  start_s: 0.0\n"
    << "parameters: paper\n"
    << "controller:\n  scheme: " << scheme << "\n"
    << extra_controller_yaml;
  return p;
}

std::vector<double> Csv::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("no column " + name);
  const size_t c = static_cast<size_t>(it - columns.begin());
  std::vector<double> v;
  for (const auto& r : rows) v.push_back(r.at(c));
  return v;
}

Csv read_csv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  if (!std::getline(in, line)) return c;
  std::istringstream h(line);
  std::string f;
  while (std::getline(h, f, ',')) c.columns.push_back(f);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    while (std::getline(ls, f, ',')) r.push_back(std::strtod(f.c_str(), nullptr));
    c.rows.push_back(std::move(r));
  }
  return c;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  return nlohmann::json::parse(in);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> shm_files() {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fastrtps_", 0) == 0 || n.rfind("fast_datasharing_", 0) == 0 ||
        n.rfind("sem.fastrtps_", 0) == 0) {
      v.push_back(n);
    }
  }
  std::sort(v.begin(), v.end());
  return v;
}

std::set<std::string> shm_files_in_use() {
  // A segment is mapped by its users; its lock file (<segment>_el) is only held open (and
  // flock()ed) by its owner, so open descriptors count as well as mappings.
  std::set<std::string> used;
  std::error_code ec;
  for (const auto& p : fs::directory_iterator("/proc", ec)) {
    const std::string pid = p.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code e2;
    for (const auto& fd : fs::directory_iterator(p.path() / "fd", e2)) {
      std::error_code e3;
      const fs::path target = fs::read_symlink(fd.path(), e3);
      if (!e3 && target.parent_path() == "/dev/shm") used.insert(target.filename().string());
    }
    std::ifstream maps(p.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const auto at = line.find("/dev/shm/");
      if (at != std::string::npos) used.insert(line.substr(at + 9));
    }
  }
  return used;
}

namespace {
int port_of(const std::string& name) {
  std::smatch m;
  static const std::regex re("^(sem\\.)?fastrtps_port([0-9]+)");
  return std::regex_search(name, m, re) ? std::atoi(m[2].str().c_str()) : -1;
}
}  // namespace

std::vector<std::string> orphan_shm_files(int domain, const std::vector<std::string>* before) {
  // Listed before the snapshot of what is in use, so that a file made in between is seen in use.
  const auto files = shm_files();
  const std::set<std::string> used = shm_files_in_use();
  const int lo = 7400 + 250 * domain, hi = lo + 249;
  std::vector<std::string> v;
  for (const auto& n : files) {
    const int port = port_of(n);
    const bool ours = port >= lo && port <= hi;
    const bool is_new =
        before != nullptr && port < 0 && !std::binary_search(before->begin(), before->end(), n);
    if ((ours || is_new) && used.count(n) == 0) v.push_back(n);
  }
  return v;
}

void remove_orphan_port_files(int domain) {
  for (const auto& n : orphan_shm_files(domain)) {
    std::error_code ec;
    fs::remove(fs::path("/dev/shm") / n, ec);
  }
}

}  // namespace gg_system
