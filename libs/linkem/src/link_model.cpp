#include "gustguard/linkem/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gustguard::linkem {

const char* to_string(Direction d) { return d == Direction::kAtoB ? "a_to_b" : "b_to_a"; }

const char* to_string(Fate f) {
  switch (f) {
    case Fate::kPass:
      return "pass";
    case Fate::kHold:
      return "hold";
    case Fate::kDrop:
      return "drop";
    case Fate::kCut:
      return "cut";
  }
  return "?";
}

void validate(const LinkConfig& c) {
  auto bad = [](const std::string& key, const std::string& what) {
    throw std::invalid_argument(key + ": expected " + what);
  };
  if (!std::isfinite(c.delay_ms) || c.delay_ms < 0.0 || c.delay_ms > 10'000.0)
    bad("delay_ms", "0..10000 ms");
  if (!std::isfinite(c.jitter_ms) || c.jitter_ms < 0.0 || c.jitter_ms > 10'000.0)
    bad("jitter_ms", "0..10000 ms");
  if (!std::isfinite(c.loss_pct) || c.loss_pct < 0.0 || c.loss_pct > 100.0)
    bad("loss_pct", "0..100 %");
  if (!c.emulate[0] && !c.emulate[1]) bad("direction", "at least one direction");
}

namespace {
// Two independent streams from one seed (SplitMix64 of the seed and of its complement).
std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

LinkModel::LinkModel(const LinkConfig& c)
    : c_(c), jitter_rng_(splitmix(c.seed)), loss_rng_(splitmix(~c.seed)) {
  validate(c_);
}

Decision LinkModel::decide(Direction d, std::int64_t now_ns, bool cut) {
  const int i = static_cast<int>(d);
  if (!c_.emulate[i]) return {Fate::kPass, now_ns};
  // Both draws for every packet (see the class comment).
  const double u_jitter = std::uniform_real_distribution<double>(-1.0, 1.0)(jitter_rng_);
  const double u_loss = std::uniform_real_distribution<double>(0.0, 100.0)(loss_rng_);
  if (cut) return {Fate::kCut, 0};
  if (u_loss < c_.loss_pct) return {Fate::kDrop, 0};
  const double delay_ms = std::max(0.0, c_.delay_ms + c_.jitter_ms * u_jitter);
  std::int64_t release = now_ns + static_cast<std::int64_t>(std::llround(delay_ms * 1e6));
  if (!c_.reorder) release = std::max(release, last_release_ns_[i]);
  last_release_ns_[i] = std::max(last_release_ns_[i], release);
  return {Fate::kHold, release};
}

void HoldQueue::push(std::int64_t release_ns, std::uint32_t id, Direction d,
                     std::int64_t arrival_ns) {
  q_.push({release_ns, next_order_++, id, d, arrival_ns});
}

std::vector<HoldQueue::Held> HoldQueue::pop_due(std::int64_t now_ns) {
  std::vector<Held> out;
  while (!q_.empty() && q_.top().release_ns <= now_ns) {
    out.push_back(q_.top());
    q_.pop();
  }
  return out;
}

std::vector<HoldQueue::Held> HoldQueue::pop_all() {
  std::vector<Held> out;
  while (!q_.empty()) {
    out.push_back(q_.top());
    q_.pop();
  }
  return out;
}

std::optional<std::int64_t> HoldQueue::next_release() const {
  if (q_.empty()) return std::nullopt;
  return q_.top().release_ns;
}

void CutControl::schedule(std::int64_t from_ns, std::int64_t until_ns) {
  if (until_ns > from_ns) windows_.push_back({from_ns, until_ns});
}

void CutControl::cut(std::int64_t now_ns, std::int64_t for_ns) {
  manual_ = true;
  manual_until_ns_ = for_ns > 0 ? now_ns + for_ns : 0;
}

void CutControl::restore() { manual_ = false; }

bool CutControl::active(std::int64_t now_ns) const {
  if (file_) return true;
  if (manual_ && (manual_until_ns_ == 0 || now_ns < manual_until_ns_)) return true;
  for (const auto& w : windows_) {
    if (now_ns >= w.from_ns && now_ns < w.until_ns) return true;
  }
  return false;
}

std::optional<std::int64_t> CutControl::next_change(std::int64_t now_ns) const {
  std::optional<std::int64_t> next;
  auto consider = [&](std::int64_t t) {
    if (t > now_ns && (!next || t < *next)) next = t;
  };
  if (manual_ && manual_until_ns_ != 0) consider(manual_until_ns_);
  for (const auto& w : windows_) {
    consider(w.from_ns);
    consider(w.until_ns);
  }
  return next;
}

void add_cut_spec(CutControl* c, const std::string& spec, std::int64_t t0_ns) {
  const auto colon = spec.find(':');
  auto fail = [&] {
    throw std::invalid_argument("--cut '" + spec +
                                "': expected AT:FOR, seconds after the start, e.g. 2.0:0.2");
  };
  if (colon == std::string::npos) fail();
  double at = 0.0, dur = 0.0;
  try {
    std::size_t n1 = 0, n2 = 0;
    at = std::stod(spec.substr(0, colon), &n1);
    dur = std::stod(spec.substr(colon + 1), &n2);
    if (n1 != colon || n2 != spec.size() - colon - 1) fail();
  } catch (const std::logic_error&) {
    fail();
  }
  if (!std::isfinite(at) || !std::isfinite(dur) || at < 0.0 || dur <= 0.0) fail();
  c->schedule(t0_ns + static_cast<std::int64_t>(at * 1e9),
              t0_ns + static_cast<std::int64_t>((at + dur) * 1e9));
}

Histogram::Histogram(std::int64_t resolution_ns, std::int64_t range_ns)
    : res_(resolution_ns), bins_(static_cast<std::size_t>(range_ns / resolution_ns) + 1, 0) {}

void Histogram::add(std::int64_t ns) {
  ns = std::max<std::int64_t>(ns, 0);
  const auto b = std::min<std::size_t>(static_cast<std::size_t>(ns / res_), bins_.size() - 1);
  ++bins_[b];
  ++n_;
  max_ = std::max(max_, ns);
}

std::int64_t Histogram::quantile(double q) const {
  if (n_ == 0) return 0;
  // The smallest bin whose cumulative count reaches ceil(q n) (nearest rank).
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n_))));
  std::uint64_t acc = 0;
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    acc += bins_[b];
    if (acc >= rank) {
      if (b + 1 == bins_.size()) return max_;  // the overflow bin
      return std::min(max_, static_cast<std::int64_t>(b + 1) * res_);
    }
  }
  return max_;
}

void Counters::count(Direction d, Fate f, std::uint32_t bytes) {
  DirectionCounters& c = dir[static_cast<int>(d)];
  ++c.packets;
  c.bytes += bytes;
  switch (f) {
    case Fate::kPass:
      ++c.passed;
      break;
    case Fate::kHold:
      break;  // counted as delayed when released
    case Fate::kDrop:
      ++c.dropped;
      break;
    case Fate::kCut:
      ++c.cut;
      break;
  }
}

}  // namespace gustguard::linkem
