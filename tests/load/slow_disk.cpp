// gustguard-slow-disk.so: a disk that writes slowly, for the processes it is preloaded into
// (LD_PRELOAD; tests/load/load_case.sh slowdisk). Each write to a regular file takes
// GG_SLOW_DISK_WRITE_MS [ms] plus its bytes at GG_SLOW_DISK_MBPS [MB/s], each fsync/fdatasync
// GG_SLOW_DISK_SYNC_MS [ms], before the real call; sockets, pipes and terminals are left alone,
// so DDS over UDP and shared memory is not slowed, only what goes to files (log.db, the logs,
// the CSVs). The delay is in the calling thread, as a slow device's would be. Unset or 0: none.
#include <dlfcn.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cstdlib>

namespace {

double env_ms(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr) return 0.0;
  const double x = std::strtod(v, nullptr);
  return x > 0 ? x : 0.0;
}

struct Config {
  double write_ms = env_ms("GG_SLOW_DISK_WRITE_MS");  // [ms] per write
  double sync_ms = env_ms("GG_SLOW_DISK_SYNC_MS");    // [ms] per fsync / fdatasync
  double mbps = env_ms("GG_SLOW_DISK_MBPS");          // [MB/s]; 0: no bandwidth limit
};

const Config& config() {
  static const Config c;
  return c;
}

bool regular(int fd) {
  struct stat st;
  return fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

void pause_ms(double ms) {
  if (ms <= 0) return;
  timespec t{static_cast<time_t>(ms / 1000),
             static_cast<long>((ms - 1000.0 * static_cast<long>(ms / 1000)) * 1e6)};
  while (nanosleep(&t, &t) != 0) {
  }
}

void before_write(int fd, size_t bytes) {
  const Config& c = config();
  if ((c.write_ms <= 0 && c.mbps <= 0) || !regular(fd)) return;
  pause_ms(c.write_ms + (c.mbps > 0 ? 1e3 * static_cast<double>(bytes) / (c.mbps * 1e6) : 0.0));
}

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* b, size_t n) {
  static auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  before_write(fd, n);
  return real(fd, b, n);
}

ssize_t pwrite(int fd, const void* b, size_t n, off_t o) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  before_write(fd, n);
  return real(fd, b, n, o);
}

ssize_t pwrite64(int fd, const void* b, size_t n, off64_t o) {
  static auto real = next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  before_write(fd, n);
  return real(fd, b, n, o);
}

ssize_t writev(int fd, const struct iovec* v, int k) {
  static auto real = next<ssize_t (*)(int, const struct iovec*, int)>("writev");
  size_t n = 0;
  for (int i = 0; i < k; ++i) n += v[i].iov_len;
  before_write(fd, n);
  return real(fd, v, k);
}

int fsync(int fd) {
  static auto real = next<int (*)(int)>("fsync");
  if (regular(fd)) pause_ms(config().sync_ms);
  return real(fd);
}

int fdatasync(int fd) {
  static auto real = next<int (*)(int)>("fdatasync");
  if (regular(fd)) pause_ms(config().sync_ms);
  return real(fd);
}

}  // extern "C"
