#pragma once
// A realtime service's own record of what it wrote (docs/decisions/0024-journal-beside-the-
// network.md): the loop copies each sample into a bounded ring preallocated at construction and
// never waits (a full ring drops the sample and counts it); a thread of normal priority, free to
// run on any CPU, serialises the ring into a file (CDR, as on the wire). At the end of the run
// the logger merges the file into log.db where the network lost samples (logger_service.cpp,
// import_journals), so the record does not depend on a best-effort subscriber keeping up.
//
// File: "GGJRNL01", u32 type name length, the type name; then per sample u32 length and the
// serialised payload; closed by u32 0xFFFFFFFF, u64 samples written, u64 samples dropped. A file
// without that end (its writer died) is read up to its last whole sample.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "gustguard/dds/participant/threads.hpp"

namespace gustguard::dds {

inline constexpr char kJournalMagic[8] = {'G', 'G', 'J', 'R', 'N', 'L', '0', '1'};
inline constexpr std::uint32_t kJournalEnd = 0xFFFFFFFFu;

template <class Msg, class PubSub>
class Journal {
 public:
  // Opens `path` (throws std::runtime_error naming it) for a ring of `capacity` samples.
  Journal(const std::string& path, std::size_t capacity)
      : path_(path), slots_(capacity), f_(std::fopen(path.c_str(), "wb")) {
    if (f_ == nullptr) throw std::runtime_error("cannot write the journal " + path);
    if (capacity == 0) throw std::invalid_argument("journal " + path + ": capacity 0");
    PubSub t;
    const std::string name = t.getName();
    const auto n = static_cast<std::uint32_t>(name.size());
    std::fwrite(kJournalMagic, 1, sizeof kJournalMagic, f_);
    std::fwrite(&n, sizeof n, 1, f_);
    std::fwrite(name.data(), 1, name.size(), f_);
    thread_ = std::thread([this] { drain_loop(); });
  }
  ~Journal() { close(); }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // The loop's side: a copy into the next slot, no lock, no allocation, no system call.
  void push(const Msg& m) noexcept {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= slots_.size()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    slots_[h % slots_.size()] = m;
    head_.store(h + 1, std::memory_order_release);
  }
  // Writes what is left and the end marker, closes the file. Returns false if the file could not
  // be written whole.
  bool close() {
    if (!thread_.joinable()) return ok_;
    stop_.store(true);
    thread_.join();
    const std::uint64_t w = written_.load(), d = dropped_.load();
    ok_ = ok_ && std::fwrite(&kJournalEnd, sizeof kJournalEnd, 1, f_) == 1 &&
          std::fwrite(&w, sizeof w, 1, f_) == 1 && std::fwrite(&d, sizeof d, 1, f_) == 1;
    ok_ = std::fclose(f_) == 0 && ok_;
    f_ = nullptr;
    return ok_;
  }
  std::uint64_t written() const { return written_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }
  const std::string& path() const { return path_; }

 private:
  void drain_loop() {
    journal_thread_to_normal_priority();
    PubSub type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
    Msg m;
    for (;;) {
      const bool last = stop_.load();
      const std::uint64_t h = head_.load(std::memory_order_acquire);
      for (std::uint64_t t = tail_.load(std::memory_order_relaxed); t < h; ++t) {
        m = slots_[t % slots_.size()];
        tail_.store(t + 1, std::memory_order_release);
        payload.length = 0;
        payload.pos = 0;
        if (!type.serialize(&m, &payload)) {
          ok_ = false;
          continue;
        }
        const std::uint32_t n = payload.length;
        ok_ = ok_ && std::fwrite(&n, sizeof n, 1, f_) == 1 &&
              std::fwrite(payload.data, 1, n, f_) == n;
        written_.fetch_add(1, std::memory_order_relaxed);
      }
      std::fflush(f_);
      if (last) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  std::string path_;
  std::vector<Msg> slots_;
  std::FILE* f_;
  std::atomic<std::uint64_t> head_{0}, tail_{0}, written_{0}, dropped_{0};
  std::atomic<bool> stop_{false};
  bool ok_ = true;  // the drain thread's until close() joins it
  std::thread thread_;
};

// The journal of `service`'s samples of `table` in `dir` (`dir/<service>.<table>.journal`, or
// `<service>-N.<table>.journal` after a restart: the logger reads the table from the name), with
// room for `samples` in its ring: the journal's thread, at normal priority, may fall that far
// behind. Empty `dir`: no journal (nullptr).
template <class Msg, class PubSub>
std::unique_ptr<Journal<Msg, PubSub>> open_journal(const std::string& dir,
                                                   const std::string& service,
                                                   const std::string& table, std::size_t samples) {
  if (dir.empty()) return nullptr;
  std::filesystem::create_directories(dir);
  // A service started again (launch.sh --restart) keeps its first start's file: <service>-N.
  std::string path = dir + "/" + service + "." + table + ".journal";
  for (int k = 1; std::filesystem::exists(path); ++k)
    path = dir + "/" + service + "-" + std::to_string(k) + "." + table + ".journal";
  return std::make_unique<Journal<Msg, PubSub>>(path, samples);
}

// Closes `j` (if any) and logs what it holds. Before the service says it finished: the logger
// merges the files once every service has.
template <class J>
void close_journal(std::unique_ptr<J>& j) {
  if (!j) return;
  if (!j->close()) spdlog::error("journal {}: could not be written whole", j->path());
  if (j->dropped() > 0)
    spdlog::warn("journal {}: {} samples dropped (its ring was full)", j->path(), j->dropped());
  spdlog::info("journal {}: {} samples", j->path(), j->written());
}

// What a journal file held.
struct JournalRead {
  std::uint64_t samples = 0;      // whole samples read
  std::uint64_t undecodable = 0;  // samples whose payload did not decode
  bool closed = false;            // the end marker was there
  std::uint64_t written = 0;      // as its writer counted them (closed only)
  std::uint64_t dropped = 0;      // the ring was full (closed only)
  std::string error;              // not a journal of this type, or unreadable
};

// Reads the journal at `path`, calling f(msg) for each sample.
template <class Msg, class PubSub>
JournalRead read_journal(const std::string& path, const std::function<void(const Msg&)>& f) {
  JournalRead r;
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (in == nullptr) {
    r.error = "cannot read " + path;
    return r;
  }
  char magic[sizeof kJournalMagic];
  std::uint32_t n = 0;
  PubSub type;
  const std::string want = type.getName();
  std::string name;
  if (std::fread(magic, 1, sizeof magic, in) != sizeof magic ||
      std::memcmp(magic, kJournalMagic, sizeof magic) != 0 ||
      std::fread(&n, sizeof n, 1, in) != 1 || n > 1024) {
    r.error = path + ": not a gustguard journal (expected " + want + ")";
  } else {
    name.resize(n);
    if (std::fread(name.data(), 1, n, in) != n || name != want)
      r.error = path + ": a journal of '" + name + "', expected " + want;
  }
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  Msg m;
  while (r.error.empty() && std::fread(&n, sizeof n, 1, in) == 1) {
    if (n == kJournalEnd) {
      r.closed = std::fread(&r.written, sizeof r.written, 1, in) == 1 &&
                 std::fread(&r.dropped, sizeof r.dropped, 1, in) == 1;
      break;
    }
    if (n > payload.max_size) {
      r.error = path + ": a sample of " + std::to_string(n) + " bytes (the type has at most " +
                std::to_string(payload.max_size) + ")";
      break;
    }
    if (std::fread(payload.data, 1, n, in) != n) break;  // cut short: its writer died
    payload.length = n;
    payload.pos = 0;
    if (!type.deserialize(&payload, &m)) {
      ++r.undecodable;
      continue;
    }
    ++r.samples;
    f(m);
  }
  std::fclose(in);
  return r;
}

}  // namespace gustguard::dds
