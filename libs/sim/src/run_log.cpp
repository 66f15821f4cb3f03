#include "gustguard/sim/run_log.hpp"

#include <algorithm>

#include "gustguard/scheme/run_summary.hpp"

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

}  // namespace

RunLog::RunLog(const scenario::Scenario& s) : s_(s), order_(s) {}

bool RunLog::add_state(long seq, std::uint64_t publish_ns) {
  if (!in_run_seq(seq)) return refuse();
  return states_.emplace(seq, publish_ns).second || refuse();
}

bool RunLog::add_truth(const TruthSample& t) {
  if (!in_run_seq(t.seq)) return refuse();
  return truth_.emplace(t.seq, t).second || refuse();
}

bool RunLog::add_plan(const nmpc::Plan& p, std::uint64_t publish_ns) {
  if (!in_run_tick(p.tick)) return refuse();
  return plans_.emplace(std::make_pair(p.tick, p.source), PlanEntry{p, publish_ns}).second ||
         refuse();
}

bool RunLog::add_command(const scheme::CommandSample& c, std::uint64_t publish_ns,
                         std::uint64_t plan_publish_ns) {
  if (!in_run_tick(c.tick)) return refuse();
  return commands_.emplace(c.tick, CommandEntry{c, publish_ns, plan_publish_ns}).second || refuse();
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

std::vector<scheme::TickRecord> RunLog::ticks() const {
  std::map<long, scheme::TickRecord> by_tick;
  auto at = [&](long k) -> scheme::TickRecord& {
    scheme::TickRecord& r = by_tick[k];
    r.tick = k;
    r.seq = order_.seq_of(k);
    return r;
  };
  // A tick's solve columns: the primary's plan, else the standby's (the lowest source).
  long solved = -1;
  for (const auto& [key, e] : plans_) {
    if (key.first == solved) continue;
    solved = key.first;
    scheme::record_solve(e.p, &at(key.first));
  }
  for (const auto& [k, e] : commands_) {
    scheme::TickRecord& r = at(k);
    r.command = e.c;
    r.has_command = true;
    // The plan indi used; if its worker died before the logger had it, the other worker's plan
    // of the same tick (in lockstep the same plan, to the bit).
    auto used = plans_.find(std::make_pair(e.c.plan_tick, e.c.plan_source));
    if (used == plans_.end()) used = plans_.lower_bound(std::make_pair(e.c.plan_tick, 0));
    if (used != plans_.end() && used->first.first != e.c.plan_tick) used = plans_.end();
    if (e.c.plan_tick >= 0 && used != plans_.end()) {
      scheme::record_plan_in_use(used->second.p, e.c.plan_age, e.c.plan_step, &r);
    }
  }
  for (const auto& [k, res] : residues_) {
    scheme::TickRecord& r = at(k);
    r.residue = res;
    r.has_residue = true;
  }
  for (const auto& [k, b] : bounds_) {
    scheme::TickRecord& r = at(k);
    r.bound_out = b.wbar;
    r.has_bound = true;
  }
  std::vector<scheme::TickRecord> out;
  out.reserve(by_tick.size());
  for (auto& [k, r] : by_tick) out.push_back(r);
  return out;
}

Trajectory RunLog::trajectory() const {
  Trajectory tr;
  tr.columns = {"t", "h", "alpha", "hdot", "alphadot", "beta", "beta_c", "gust"};
  const bool staged = s_.closed_loop();
  std::map<long, std::vector<double>> extra;  // by tick
  if (staged) {
    const auto& cols = scheme::tick_columns();
    tr.columns.insert(tr.columns.end(), cols.begin(), cols.end());
    for (const scheme::TickRecord& r : ticks()) scheme::tick_values(r, &extra[r.tick]);
  }
  std::vector<double> none;
  if (staged) scheme::tick_values(scheme::TickRecord{}, &none);
  tr.rows.reserve(truth_.size());
  for (const auto& [seq, m] : truth_) {
    std::vector<double> row = {m.t, m.x[0], m.x[1], m.x[2], m.x[3], m.x[4], m.beta_c, m.gust_mps};
    if (staged) {
      const auto e = extra.find(order_.tick_of(seq));
      const std::vector<double>& v = e != extra.end() ? e->second : none;
      row.insert(row.end(), v.begin(), v.end());
    }
    tr.rows.push_back(std::move(row));
  }
  return tr;
}

nlohmann::json RunLog::summary(const Trajectory& tr) const {
  nlohmann::json summary = summary_json(s_, tr);
  if (s_.closed_loop()) {
    scheme::RunSummary sum;
    for (const scheme::TickRecord& r : ticks()) sum.add_tick(r, s_.controller.wbar_online);
    sum.write(&summary, s_.controller.wbar_online, s_.controller.wbar);
  }
  return summary;
}

nlohmann::json RunLog::completeness() const {
  const long n = order_.last_seq();
  // Every key is a sample of this run (add_* refused the rest): the count is bounded by n.
  const long missing = n + 1 - static_cast<long>(states_.size());
  return {{"samples",
           {{"state", states_.size()},
            {"truth", truth_.size()},
            {"plan", plans_.size()},
            {"command", commands_.size()},
            {"residue", residues_.size()},
            {"bound", bounds_.size()}}},
          {"expected_samples", n + 1},
          {"expected_ticks", order_.last_tick() + 1},
          {"missing_state_seqs", missing},
          {"outside_run_or_repeated", refused_},
          {"end_of_run_seen", end_seen()}};
}

nlohmann::json RunLog::latency_ms() const {
  std::vector<double> state_plan, state_cmd, plan_cmd;
  for (const auto& [key, e] : plans_) {
    const auto it = states_.find(e.p.seq);
    if (it != states_.end()) state_plan.push_back(ms_between(it->second, e.publish_ns));
  }
  for (const auto& [tick, e] : commands_) {
    const auto it = states_.find(e.c.seq);
    if (it != states_.end()) state_cmd.push_back(ms_between(it->second, e.publish_ns));
    if (e.plan_publish_ns != 0) plan_cmd.push_back(ms_between(e.plan_publish_ns, e.publish_ns));
  }
  return {{"state_to_plan", stats_ms(std::move(state_plan))},
          {"state_to_command", stats_ms(std::move(state_cmd))},
          {"plan_to_command", stats_ms(std::move(plan_cmd))}};
}

double RunLog::run_wall_s() const {
  if (states_.size() < 2) return 0.0;
  return ms_between(states_.begin()->second, states_.rbegin()->second) * 1e-3;
}

}  // namespace gustguard::sim
