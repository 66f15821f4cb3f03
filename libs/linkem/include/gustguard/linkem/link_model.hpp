#pragma once
// What a link emulator does to each packet, apart from how packets are caught (NFQUEUE or a
// netem qdisc): the delay (fixed plus jitter, seeded), the loss (a percentage), the cuts (a
// schedule, a manual switch, a control file) and the order in which held packets are released.
// No netfilter or DDS here: services/linkem feeds it packets and carries out its decisions.
//
// Times are CLOCK_MONOTONIC nanoseconds [ns] throughout.
#include <cstdint>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

namespace gustguard::linkem {

// a_to_b: packets leaving namespace a through its veth; b_to_a: packets arriving in a from it.
enum class Direction : int { kAtoB = 0, kBtoA = 1 };
inline constexpr int kDirections = 2;
const char* to_string(Direction d);  // "a_to_b" | "b_to_a"

struct LinkConfig {
  double delay_ms = 0.0;   // [ms] one-way, added to each packet
  double jitter_ms = 0.0;  // [ms] each packet's delay is delay_ms + U(-jitter_ms, +jitter_ms)
  double loss_pct = 0.0;   // [%] each packet independently
  // false: a direction's packets leave in the order they came (a packet is never released before
  // the one ahead of it, so jitter only ever lengthens a delay); true: each leaves at its own
  // release time, so jitter may reorder them (what netem does).
  bool reorder = false;
  std::uint64_t seed = 1;  // jitter and loss draws; the same seed gives the same sequence
  bool emulate[kDirections] = {true, true};
};

// Throws std::invalid_argument naming the field and what was expected.
void validate(const LinkConfig& c);

enum class Fate { kPass, kHold, kDrop, kCut };
const char* to_string(Fate f);

struct Decision {
  Fate fate = Fate::kPass;
  std::int64_t release_ns = 0;  // kHold: when to let it go
};

// The per-packet decisions. Every packet of an emulated direction draws its jitter and its loss,
// whatever its fate, so a cut does not shift the random sequence of the packets after it.
class LinkModel {
 public:
  explicit LinkModel(const LinkConfig& c);  // validates
  // A packet of direction d seen at now_ns; `cut`: the link is cut at that moment.
  Decision decide(Direction d, std::int64_t now_ns, bool cut);
  const LinkConfig& config() const { return c_; }

 private:
  LinkConfig c_;
  std::mt19937_64 jitter_rng_, loss_rng_;
  std::int64_t last_release_ns_[kDirections] = {0, 0};
};

// Packets held until their release time; released in order of release time, ties (and, without
// reordering, equal times) in order of arrival.
class HoldQueue {
 public:
  void push(std::int64_t release_ns, std::uint32_t id, Direction d, std::int64_t arrival_ns);
  struct Held {
    std::int64_t release_ns;
    std::uint64_t order;
    std::uint32_t id;  // the packet's NFQUEUE id
    Direction dir;
    std::int64_t arrival_ns;
    bool operator>(const Held& o) const {
      return release_ns != o.release_ns ? release_ns > o.release_ns : order > o.order;
    }
  };
  // The packets due at now_ns, earliest first.
  std::vector<Held> pop_due(std::int64_t now_ns);
  std::vector<Held> pop_all();
  std::optional<std::int64_t> next_release() const;
  std::size_t size() const { return q_.size(); }

 private:
  std::priority_queue<Held, std::vector<Held>, std::greater<Held>> q_;
  std::uint64_t next_order_ = 0;
};

// When the link is cut: scheduled windows, a manual cut (until restored, or for a while) and a
// control file (cut while it exists). The link is cut when any of them says so.
class CutControl {
 public:
  void schedule(std::int64_t from_ns, std::int64_t until_ns);
  // A manual cut from now_ns; for_ns > 0: it ends by itself then, else at restore().
  void cut(std::int64_t now_ns, std::int64_t for_ns = 0);
  void restore();
  void set_file_present(bool present) { file_ = present; }
  bool active(std::int64_t now_ns) const;
  // The next moment after now_ns at which a scheduled window or a timed cut begins or ends.
  std::optional<std::int64_t> next_change(std::int64_t now_ns) const;

 private:
  struct Window {
    std::int64_t from_ns, until_ns;
  };
  std::vector<Window> windows_;
  bool manual_ = false;
  std::int64_t manual_until_ns_ = 0;  // 0: until restore()
  bool file_ = false;
};

// "AT:FOR" -> a window starting AT seconds after `t0_ns`, lasting FOR seconds. Throws
// std::invalid_argument naming the text and what was expected.
void add_cut_spec(CutControl* c, const std::string& spec, std::int64_t t0_ns);

// A distribution of durations [ns] at a fixed resolution: count, quantiles, maximum. Values
// beyond the range land in the last bin (the maximum stays exact).
class Histogram {
 public:
  Histogram(std::int64_t resolution_ns = 10'000, std::int64_t range_ns = 1'000'000'000);
  void add(std::int64_t ns);
  std::uint64_t count() const { return n_; }
  // The upper edge of the bin holding the q-quantile (0..1) [ns]; 0 when empty.
  std::int64_t quantile(double q) const;
  std::int64_t max() const { return max_; }

 private:
  std::int64_t res_;
  std::vector<std::uint64_t> bins_;
  std::uint64_t n_ = 0;
  std::int64_t max_ = 0;
};

// What the emulator did, per direction.
struct DirectionCounters {
  std::uint64_t packets = 0;              // seen
  std::uint64_t bytes = 0;                // their IP length [B]
  std::uint64_t delayed = 0;              // held and released
  std::uint64_t dropped = 0;              // lost (loss_pct)
  std::uint64_t cut = 0;                  // dropped because the link was cut
  std::uint64_t passed = 0;               // let through at once (direction not emulated)
  Histogram hold{10'000, 2'000'000'000};  // [ns] arrival in the emulator -> release
  Histogram late{1'000, 100'000'000};     // [ns] release -> its due time (the emulator's lag)
};

struct Counters {
  DirectionCounters dir[kDirections];
  std::uint64_t cuts = 0;          // times the link went down
  double cut_s = 0.0;              // [s] total time it was down
  std::uint64_t queue_errors = 0;  // netlink buffer overruns (packets the kernel may have lost)
  std::size_t max_held = 0;
  void count(Direction d, Fate f, std::uint32_t bytes);
};

}  // namespace gustguard::linkem
