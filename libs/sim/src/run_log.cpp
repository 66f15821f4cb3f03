#include "gustguard/sim/run_log.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "gustguard/scheme/run_summary.hpp"
#include "gustguard/sim/window_metrics.hpp"

namespace gustguard::sim {

namespace {

nlohmann::json stats_ms(std::vector<double> v) {
  // No samples on this hop (open loop): zeros with n = 0, so readers find every key.
  if (v.empty()) return {{"median", 0.0}, {"p99", 0.0}, {"max", 0.0}, {"n", 0}};
  const double mx = *std::max_element(v.begin(), v.end());
  const std::size_t n = v.size();
  return {{"median", scheme::percentile(v, 0.5)},
          {"p99", scheme::percentile(v, 0.99)},
          {"max", mx},
          {"n", n}};
}

double ms_between(std::uint64_t from_ns, std::uint64_t to_ns) {
  return (static_cast<double>(to_ns) - static_cast<double>(from_ns)) * 1e-6;
}

using Key = std::pair<long, long>;
Key key_of(const StateRow& r) { return {r.seq, 0}; }
Key key_of(const TruthSample& r) { return {r.seq, 0}; }
Key key_of(const PlanRow& r) { return {r.p.tick, r.p.source}; }
Key key_of(const CommandRow& r) { return {r.c.tick, 0}; }
Key key_of(const scheme::ResidueSample& r) { return {r.tick, 0}; }
Key key_of(const scheme::BoundSample& r) { return {r.tick, 0}; }

// A source's stream with its head in view: samples outside the run and repeats of a key (the
// stream is sorted, so a repeat follows the first) are refused and counted.
template <class T>
class Sorted {
 public:
  Sorted(std::unique_ptr<Stream<T>> s, long last, std::uint64_t* refused)
      : s_(std::move(s)), last_(last), refused_(refused) {
    fill();
  }
  bool has() const { return has_; }
  const T& head() const { return head_; }
  long head_key() const { return key_of(head_).first; }
  void pop() {
    ++taken_;
    fill();
  }
  std::uint64_t taken() const { return taken_; }  // distinct samples of the run popped

 private:
  void fill() {
    has_ = false;
    while (s_->next(&head_)) {
      const Key k = key_of(head_);
      if (k.first < 0 || k.first > last_ || (seen_ && k == prev_)) {
        ++*refused_;
        continue;
      }
      prev_ = k;
      seen_ = has_ = true;
      return;
    }
  }
  std::unique_ptr<Stream<T>> s_;
  long last_;
  std::uint64_t* refused_;
  T head_{};
  bool has_ = false, seen_ = false;
  Key prev_{};
  std::uint64_t taken_ = 0;
};

// The state stamps of the last kWindow seqs asked for (the hops are measured from them).
class StateStamps {
 public:
  // A plan is solved from a state at most a few ticks old: 10 s covers any the worker would use.
  static constexpr long kWindow = 10000;  // [samples]
  StateStamps(const RunSource& src, long last, std::uint64_t* refused)
      : s_(src.read_states(), last, refused) {}

  bool stamp(long seq, std::uint64_t* out) {
    while (s_.has() && s_.head().seq <= seq) take();
    newest_asked_ = std::max(newest_asked_, seq);
    while (!w_.empty() && w_.front().seq < newest_asked_ - kWindow) w_.pop_front();
    const auto it = std::lower_bound(w_.begin(), w_.end(), seq,
                                     [](const StateRow& r, long s) { return r.seq < s; });
    if (it == w_.end() || it->seq != seq) return false;
    *out = it->publish_ns;
    return true;
  }
  void drain() {
    while (s_.has()) take();
  }
  std::uint64_t count() const { return s_.taken(); }
  std::uint64_t first_ns() const { return first_ns_; }
  std::uint64_t last_ns() const { return last_ns_; }

 private:
  void take() {
    const StateRow& r = s_.head();
    if (s_.taken() == 0) first_ns_ = r.publish_ns;
    last_ns_ = r.publish_ns;
    w_.push_back(r);
    s_.pop();
    while (w_.size() > static_cast<std::size_t>(2 * kWindow)) w_.pop_front();
  }
  Sorted<StateRow> s_;
  std::deque<StateRow> w_;
  long newest_asked_ = LONG_MIN;
  std::uint64_t first_ns_ = 0, last_ns_ = 0;
};

// The run's tick records in tick order, one per tick with a sample of any kind, made from the
// plans, commands, residues and bounds of the tick (as the in-process StagedScheme makes them).
class TickRecords {
 public:
  // Plans kept behind the newest tick for the commands that use them [ticks]: 10 s.
  static constexpr long kPlanWindow = 1000;

  TickRecords(const scenario::Scenario& s, const RunSource& src, std::uint64_t* refused,
              StateStamps* stamps)
      : order_(s),
        src_(src),
        plans_(src.read_plans(), order_.last_tick(), refused),
        commands_(src.read_commands(), order_.last_tick(), refused),
        residues_(src.read_residues(), order_.last_tick(), refused),
        bounds_(src.read_bounds(), order_.last_tick(), refused),
        stamps_(stamps) {}

  // The next record, if its tick is at most up_to.
  bool next(long up_to, scheme::TickRecord* r) {
    long k = LONG_MAX;
    if (plans_.has()) k = std::min(k, plans_.head_key());
    if (commands_.has()) k = std::min(k, commands_.head_key());
    if (residues_.has()) k = std::min(k, residues_.head_key());
    if (bounds_.has()) k = std::min(k, bounds_.head_key());
    const auto ahead = window_.upper_bound({done_, LONG_MAX});  // plans read ahead of done_
    if (ahead != window_.end()) k = std::min(k, ahead->first.first);
    if (k == LONG_MAX || k > up_to) return false;
    make(k, r);
    done_ = k;
    return true;
  }

  std::uint64_t plans() const { return plans_.taken(); }
  std::uint64_t commands() const { return commands_.taken(); }
  std::uint64_t residues() const { return residues_.taken(); }
  std::uint64_t bounds() const { return bounds_.taken(); }
  std::vector<double> state_plan, state_cmd, plan_cmd;  // [ms] the hops

 private:
  void pull_plans_to(long tick) {
    while (plans_.has() && plans_.head_key() <= tick) {
      window_.emplace(key_of(plans_.head()), plans_.head());
      plans_.pop();
    }
  }
  // The plan of (tick, source) a command used, else the lowest source's of the tick.
  const PlanRow* plan_used(long tick, int source) {
    pull_plans_to(tick);
    const std::map<Key, PlanRow>* in = &window_;
    if (window_.empty() || tick < window_.begin()->first.first) {
      // Older than the window: the source's plans of the tick, once for every command that uses
      // them (a stopped worker's last plan is used for the rest of the run).
      if (old_tick_ != tick) {
        old_.clear();
        old_tick_ = tick;
        auto st = src_.read_plans_of(tick);
        PlanRow p;
        while (st->next(&p)) old_.emplace(key_of(p), p);
      }
      in = &old_;
    }
    auto it = in->find({tick, source});
    if (it == in->end()) it = in->lower_bound({tick, 0});
    if (it == in->end() || it->first.first != tick) return nullptr;
    return &it->second;
  }

  void make(long k, scheme::TickRecord* out) {
    scheme::TickRecord r;
    r.tick = k;
    r.seq = order_.seq_of(k);
    pull_plans_to(k);
    // The tick's solve columns: the primary's plan, else the standby's (the lowest source).
    for (auto it = window_.lower_bound({k, LONG_MIN}); it != window_.end() && it->first.first == k;
         ++it) {
      if (!r.solved) scheme::record_solve(it->second.p, &r);
      std::uint64_t ns = 0;
      if (stamps_->stamp(it->second.p.seq, &ns))
        state_plan.push_back(ms_between(ns, it->second.publish_ns));
    }
    if (commands_.has() && commands_.head_key() == k) {
      const CommandRow e = commands_.head();
      commands_.pop();
      r.command = e.c;
      r.has_command = true;
      // The plan indi used; if its worker died before the logger had it, the other worker's plan
      // of the same tick (in lockstep the same plan, to the bit).
      if (e.c.plan_tick >= 0) {
        if (const PlanRow* used = plan_used(e.c.plan_tick, e.c.plan_source)) {
          scheme::record_plan_in_use(used->p, e.c.plan_age, e.c.plan_step, &r);
        }
      }
      std::uint64_t ns = 0;
      if (stamps_->stamp(e.c.seq, &ns)) state_cmd.push_back(ms_between(ns, e.publish_ns));
      if (e.plan_publish_ns != 0) plan_cmd.push_back(ms_between(e.plan_publish_ns, e.publish_ns));
    }
    if (residues_.has() && residues_.head_key() == k) {
      r.residue = residues_.head();
      r.has_residue = true;
      residues_.pop();
    }
    if (bounds_.has() && bounds_.head_key() == k) {
      r.bound_out = bounds_.head().wbar;
      r.has_bound = true;
      bounds_.pop();
    }
    // Keep the plans a later command may still use.
    while (!window_.empty() && window_.begin()->first.first < k - kPlanWindow) {
      window_.erase(window_.begin());
    }
    *out = r;
  }

  scheme::TickOrder order_;
  const RunSource& src_;
  Sorted<PlanRow> plans_;
  Sorted<CommandRow> commands_;
  Sorted<scheme::ResidueSample> residues_;
  Sorted<scheme::BoundSample> bounds_;
  StateStamps* stamps_;
  std::map<Key, PlanRow> window_;  // plans read, of the last kPlanWindow ticks and read ahead
  std::map<Key, PlanRow> old_;     // plans of old_tick_ (before the window)
  long old_tick_ = LONG_MIN;
  long done_ = LONG_MIN;  // newest tick made
};

}  // namespace

std::vector<std::string> trajectory_columns(const scenario::Scenario& s) {
  std::vector<std::string> c = {"t", "h", "alpha", "hdot", "alphadot", "beta", "beta_c", "gust"};
  if (s.closed_loop()) {
    const auto& cols = scheme::tick_columns();
    c.insert(c.end(), cols.begin(), cols.end());
  }
  return c;
}

TrajectoryCsv::TrajectoryCsv(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), f_(std::fopen(path.c_str(), "w")) {
  if (f_ == nullptr) throw std::runtime_error("cannot write " + path);
  for (size_t c = 0; c < columns.size(); ++c) {
    std::fprintf(f_, "%s%s", c ? "," : "", columns[c].c_str());
  }
  std::fputc('\n', f_);
}

TrajectoryCsv::~TrajectoryCsv() {
  if (f_ != nullptr) std::fclose(f_);
}

void TrajectoryCsv::row(const std::vector<double>& r) {
  // As write_trajectory_csv: time to the microsecond, values with full precision.
  std::fprintf(f_, "%.6f", r[0]);
  for (size_t c = 1; c < r.size(); ++c) std::fprintf(f_, ",%.17g", r[c]);
  std::fputc('\n', f_);
}

void TrajectoryCsv::close() {
  std::FILE* f = f_;
  f_ = nullptr;
  if (f != nullptr && std::fclose(f) != 0) throw std::runtime_error("cannot write " + path_);
}

void MetricsAccumulator::add(double t, double h, double alpha) {
  const double a = model::rad2deg(alpha);
  lo_ = std::min(lo_, a);
  hi_ = std::max(hi_, a);
  peak_plunge_ = std::max(peak_plunge_, std::fabs(h));
  const bool above = std::fabs(a) > limit_deg_;
  // compute_metrics adds the step of the first two rows once per row above the limit, from the
  // first row on: the first row's share waits for the second.
  if (n_ == 0) {
    t0_ = t;
    first_above_ = above;
  } else {
    if (n_ == 1) {
      dt_ = t - t0_;
      if (first_above_) above_s_ += dt_;
    }
    if (above) above_s_ += dt_;
  }
  ++n_;
  t_end_ = t;
  tail_.emplace_back(t, a);
  while (tail_[tail_start_].first < t - 2.0) ++tail_start_;
  if (tail_start_ > 4096 && tail_start_ * 2 > tail_.size()) {
    tail_.erase(tail_.begin(), tail_.begin() + static_cast<std::ptrdiff_t>(tail_start_));
    tail_start_ = 0;
  }
}

Metrics MetricsAccumulator::metrics() const {
  Metrics m;
  if (n_ == 0) return m;
  double llo = 1e300, lhi = -1e300, ls = 0, lss = 0, ln = 0;
  for (std::size_t i = tail_start_; i < tail_.size(); ++i) {
    if (tail_[i].first >= t_end_ - 1.0 - 1e-9) {
      const double a = tail_[i].second;
      llo = std::min(llo, a);
      lhi = std::max(lhi, a);
      ls += a;
      lss += a * a;
      ln += 1;
    }
  }
  if (ln > 0)
    m.lco_rms_amplitude_deg = std::sqrt(2.0 * std::max(0.0, lss / ln - (ls / ln) * (ls / ln)));
  m.max_pitch_deg = hi_;
  m.min_pitch_deg = lo_;
  m.peak_pitch_deg = std::max(std::fabs(hi_), std::fabs(lo_));
  m.peak_plunge_m = peak_plunge_;
  m.lco_pitch_amplitude_deg = 0.5 * (lhi - llo);
  m.time_above_limit_s = above_s_;
  return m;
}

RunOutputs rebuild_run(const scenario::Scenario& s, const RunSource& src, const RowSink& row) {
  const scheme::TickOrder order(s);
  const bool staged = s.closed_loop();
  std::uint64_t refused = src.refused_before();
  StateStamps stamps(src, order.last_seq(), &refused);
  TickRecords ticks(s, src, &refused, &stamps);
  Sorted<TruthSample> truth(src.read_truth(), order.last_seq(), &refused);
  scheme::RunSummary sum;
  MetricsAccumulator metrics(s.controller.tightening.limit_deg);
  WindowMetrics windows(s);

  std::vector<double> none, values, out;
  if (staged) scheme::tick_values(scheme::TickRecord{}, &none);
  long values_tick = LONG_MIN;
  bool end_seen = false;
  scheme::TickRecord r;
  auto take_tick = [&](const scheme::TickRecord& rec) {
    if (staged) sum.add_tick(rec, s.controller.wbar_online);
  };
  RunOutputs o;
  // The seqs no truth row holds, as [first, last] ranges: the first kGapsListed of them.
  constexpr std::size_t kGapsListed = 10;
  nlohmann::json gaps = nlohmann::json::array();
  long gap_ranges = 0, prev_seq = -1;
  auto gap_to = [&](long next_seq) {
    if (next_seq <= prev_seq + 1) return;
    ++gap_ranges;
    if (gaps.size() < kGapsListed) gaps.push_back({prev_seq + 1, next_seq - 1});
  };
  for (; truth.has(); truth.pop()) {
    const TruthSample& m = truth.head();
    gap_to(m.seq);
    prev_seq = m.seq;
    const long k = order.tick_of(m.seq);
    if (k != values_tick) {
      // Every record up to this row's tick goes into the summary; this tick's gives the columns.
      const std::vector<double>* v = &none;
      while (ticks.next(k, &r)) {
        take_tick(r);
        if (r.tick == k && staged) {
          values.clear();
          scheme::tick_values(r, &values);
          v = &values;
        }
      }
      if (v == &none) values = none;
      values_tick = k;
    }
    metrics.add(m.t, m.x[0], m.x[1]);
    windows.add(m.t, m.x[1], m.gust_mps);
    if (m.seq == order.last_seq()) end_seen = true;
    ++o.rows;
    if (row) {
      out = {m.t, m.x[0], m.x[1], m.x[2], m.x[3], m.x[4], m.beta_c, m.gust_mps};
      if (staged) out.insert(out.end(), values.begin(), values.end());
      row(out);
    }
  }
  gap_to(order.last_seq() + 1);
  while (ticks.next(LONG_MAX, &r)) take_tick(r);
  stamps.drain();

  Trajectory no_rows;
  no_rows.columns = trajectory_columns(s);
  o.summary = summary_json(s, no_rows);
  const Metrics mm = metrics.metrics();
  o.summary["max_pitch_deg"] = mm.max_pitch_deg;
  o.summary["min_pitch_deg"] = mm.min_pitch_deg;
  o.summary["peak_pitch_deg"] = mm.peak_pitch_deg;
  o.summary["peak_plunge_m"] = mm.peak_plunge_m;
  o.summary["lco_pitch_amplitude_deg"] = mm.lco_pitch_amplitude_deg;
  o.summary["lco_rms_amplitude_deg"] = mm.lco_rms_amplitude_deg;
  o.summary["windows"] = windows.json();
  o.summary["time_above_20deg_s"] = mm.time_above_limit_s;
  if (staged) sum.write(&o.summary, s.controller.wbar_online, s.controller.wbar);

  const long n = order.last_seq();
  o.states = static_cast<long>(stamps.count());
  // Every sample counted is of this run (the rest were refused): the count is bounded by n.
  o.completeness = {{"samples",
                     {{"state", stamps.count()},
                      {"truth", truth.taken()},
                      {"plan", ticks.plans()},
                      {"command", ticks.commands()},
                      {"residue", ticks.residues()},
                      {"bound", ticks.bounds()}}},
                    {"expected_samples", n + 1},
                    {"expected_ticks", order.last_tick() + 1},
                    {"missing_state_seqs", n + 1 - o.states},
                    {"outside_run_or_repeated", refused},
                    {"end_of_run_seen", end_seen}};
  // Incomplete is loud: what is missing, and no figure of the trajectory computed over a gap
  // passed off as the run's (docs/architecture.md, "Logger and launch.sh").
  const long missing_truth = n + 1 - static_cast<long>(truth.taken());
  const long ticks_n = order.last_tick() + 1;
  o.completeness["missing"] = {
      {"truth_rows", missing_truth},
      {"state_seqs", n + 1 - o.states},
      {"command_ticks", staged ? ticks_n - static_cast<long>(ticks.commands()) : 0},
      {"residue_ticks", staged ? ticks_n - static_cast<long>(ticks.residues()) : 0},
      {"truth_gaps", gap_ranges},
      {"first_truth_gaps", gaps}};
  o.completeness["record_complete"] = missing_truth == 0 && n + 1 - o.states == 0 && end_seen;
  if (missing_truth > 0) {
    nlohmann::json over = {{"missing_rows", missing_truth},
                           {"rows", o.rows},
                           {"why", "computed over the trajectory rows present only"}};
    for (const char* k :
         {"max_pitch_deg", "min_pitch_deg", "peak_pitch_deg", "peak_plunge_m",
          "lco_pitch_amplitude_deg", "lco_rms_amplitude_deg", "time_above_20deg_s"}) {
      if (!o.summary.contains(k)) continue;
      over[k] = o.summary[k];
      o.summary[k] = nullptr;
    }
    o.summary["over_gaps"] = over;
  }
  o.latency_ms = {{"state_to_plan", stats_ms(std::move(ticks.state_plan))},
                  {"state_to_command", stats_ms(std::move(ticks.state_cmd))},
                  {"plan_to_command", stats_ms(std::move(ticks.plan_cmd))}};
  if (stamps.count() >= 2) o.run_wall_s = ms_between(stamps.first_ns(), stamps.last_ns()) * 1e-3;
  return o;
}

// ---- RunLog: the record in memory ----

namespace {
// A map's values in key order.
template <class M, class T>
class MapStream : public Stream<T> {
 public:
  explicit MapStream(const M& m) : it_(m.begin()), end_(m.end()) {}
  bool next(T* out) override {
    if (it_ == end_) return false;
    *out = it_->second;
    ++it_;
    return true;
  }

 private:
  typename M::const_iterator it_, end_;
};
template <class T, class M>
std::unique_ptr<Stream<T>> stream_of(const M& m) {
  return std::make_unique<MapStream<M, T>>(m);
}
}  // namespace

RunLog::RunLog(const scenario::Scenario& s) : s_(s), order_(s) {}

bool RunLog::add_state(long seq, std::uint64_t publish_ns) {
  if (!in_run_seq(seq)) return refuse();
  return states_.emplace(seq, StateRow{seq, publish_ns}).second || refuse();
}

bool RunLog::add_truth(const TruthSample& t) {
  if (!in_run_seq(t.seq)) return refuse();
  return truth_.emplace(t.seq, t).second || refuse();
}

bool RunLog::add_plan(const nmpc::Plan& p, std::uint64_t publish_ns) {
  if (!in_run_tick(p.tick)) return refuse();
  return plans_.emplace(std::make_pair(p.tick, p.source), PlanRow{p, publish_ns}).second ||
         refuse();
}

bool RunLog::add_command(const scheme::CommandSample& c, std::uint64_t publish_ns,
                         std::uint64_t plan_publish_ns) {
  if (!in_run_tick(c.tick)) return refuse();
  return commands_.emplace(c.tick, CommandRow{c, publish_ns, plan_publish_ns}).second || refuse();
}

bool RunLog::add_residue(const scheme::ResidueSample& r) {
  if (!in_run_tick(r.tick)) return refuse();
  return residues_.emplace(r.tick, r).second || refuse();
}

bool RunLog::add_bound(const scheme::BoundSample& b) {
  if (!in_run_tick(b.tick)) return refuse();
  return bounds_.emplace(b.tick, b).second || refuse();
}

bool RunLog::end_seen() const { return truth_.count(order_.last_seq()) > 0; }

Trajectory RunLog::trajectory() const {
  Trajectory tr;
  tr.columns = trajectory_columns(s_);
  tr.rows.reserve(truth_.size());
  rebuild_run(s_, *this, [&](const std::vector<double>& r) { tr.rows.push_back(r); });
  return tr;
}

nlohmann::json RunLog::summary(const Trajectory& tr) const {
  nlohmann::json j = rebuild_run(s_, *this, {}).summary;
  const nlohmann::json of_tr = summary_json(s_, tr);
  for (auto it = of_tr.begin(); it != of_tr.end(); ++it) j[it.key()] = it.value();
  return j;
}

std::unique_ptr<Stream<StateRow>> RunLog::read_states() const {
  return stream_of<StateRow>(states_);
}
std::unique_ptr<Stream<TruthSample>> RunLog::read_truth() const {
  return stream_of<TruthSample>(truth_);
}
std::unique_ptr<Stream<PlanRow>> RunLog::read_plans() const { return stream_of<PlanRow>(plans_); }
std::unique_ptr<Stream<CommandRow>> RunLog::read_commands() const {
  return stream_of<CommandRow>(commands_);
}
std::unique_ptr<Stream<scheme::ResidueSample>> RunLog::read_residues() const {
  return stream_of<scheme::ResidueSample>(residues_);
}
std::unique_ptr<Stream<scheme::BoundSample>> RunLog::read_bounds() const {
  return stream_of<scheme::BoundSample>(bounds_);
}
std::unique_ptr<Stream<PlanRow>> RunLog::read_plans_of(long tick) const {
  std::map<std::pair<long, int>, PlanRow> of;
  for (auto it = plans_.lower_bound({tick, INT_MIN}); it != plans_.end() && it->first.first == tick;
       ++it) {
    of.insert(*it);
  }
  struct Owned : Stream<PlanRow> {
    std::map<std::pair<long, int>, PlanRow> m;
    std::map<std::pair<long, int>, PlanRow>::const_iterator it;
    bool next(PlanRow* out) override {
      if (it == m.end()) return false;
      *out = (it++)->second;
      return true;
    }
  };
  auto s = std::make_unique<Owned>();
  s->m = std::move(of);
  s->it = s->m.begin();
  return s;
}

}  // namespace gustguard::sim
