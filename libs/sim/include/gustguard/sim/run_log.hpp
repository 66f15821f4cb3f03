#pragma once
// A distributed run as its logger received it, in library types, and the run's outputs rebuilt
// from it exactly as the in-process runner writes them: trajectory.csv (rows from the truth, the
// staged scheme's columns from each tick's record), the summary's figures, and what only a
// distributed run has (completeness, per-hop latencies). No DDS here: the logger converts each
// sample and adds it.
//
// Everything is bounded by the run's own length: a sample whose seq or tick lies outside the run
// is refused (counted), so no sample, however far in the future, can make the end-of-run work
// longer than the run.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"
#include "gustguard/scheme/tick_record.hpp"
#include "gustguard/sim/run.hpp"

namespace gustguard::sim {

// What the plant integrated over [seq, seq+1): the true state, the gust and the command applied.
struct TruthSample {
  long seq = -1;
  double t = 0.0;  // [s]
  model::State x = model::State::Zero();
  double gust_mps = 0.0;        // [m/s]
  double beta_c = 0.0;          // [rad] applied
  double command_age_ms = 0.0;  // [ms]
  int command_source = 0;       // scheme::CommandHold::Source
};

class RunLog {
 public:
  explicit RunLog(const scenario::Scenario& s);

  // Each keeps the first sample of its seq or tick; false for a repeat or one outside the run.
  bool add_state(long seq, std::uint64_t publish_ns);
  bool add_truth(const TruthSample& t);
  bool add_plan(const nmpc::Plan& p, std::uint64_t publish_ns);
  bool add_command(const scheme::CommandSample& c, std::uint64_t publish_ns,
                   std::uint64_t plan_publish_ns);
  bool add_residue(const scheme::ResidueSample& r);
  bool add_bound(const scheme::BoundSample& b);

  std::uint64_t refused() const { return refused_; }  // repeats and samples outside the run
  long newest_seq() const { return states_.empty() ? -1 : states_.rbegin()->first; }
  std::size_t states() const { return states_.size(); }
  bool end_seen() const;  // the truth of the last sample is here

  // One record per tick that has a sample of any kind.
  std::vector<scheme::TickRecord> ticks() const;
  // As sim::run returns it for the same scenario.
  Trajectory trajectory() const;
  // summary_json() of the trajectory plus, for staged schemes, StagedScheme::summarize()'s figures.
  nlohmann::json summary(const Trajectory& tr) const;
  // Sample counts against a full run's, and the state seqs missing.
  nlohmann::json completeness() const;
  // latency_ms.{state_to_plan,state_to_command,plan_to_command}.{median,p99,max,n} [ms] from the
  // publish stamps (wall clock of each writer's host).
  nlohmann::json latency_ms() const;
  // [s] wall time from the first to the last state's publication (0 with fewer than two).
  double run_wall_s() const;

 private:
  struct Stamped {
    std::uint64_t publish_ns = 0;
  };
  struct CommandEntry {
    scheme::CommandSample c;
    std::uint64_t publish_ns = 0, plan_publish_ns = 0;
  };
  struct PlanEntry {
    nmpc::Plan p;
    std::uint64_t publish_ns = 0;
  };
  bool in_run_seq(long seq) const { return seq >= 0 && seq <= order_.last_seq(); }
  bool in_run_tick(long tick) const { return tick >= 0 && tick <= order_.last_tick(); }
  bool refuse() {
    ++refused_;
    return false;
  }

  scenario::Scenario s_;
  scheme::TickOrder order_;
  std::map<long, std::uint64_t> states_;  // seq -> publish stamp
  std::map<long, TruthSample> truth_;     // by seq
  // By (tick, source): with a standby worker two plans per tick.
  std::map<std::pair<long, int>, PlanEntry> plans_;
  std::map<long, CommandEntry> commands_;
  std::map<long, scheme::ResidueSample> residues_;
  std::map<long, scheme::BoundSample> bounds_;
  std::uint64_t refused_ = 0;
};

}  // namespace gustguard::sim
