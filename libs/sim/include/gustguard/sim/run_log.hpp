#pragma once
// A distributed run as its logger recorded it, and the run's outputs rebuilt from it exactly as
// the in-process runner writes them: trajectory.csv (rows from the truth, the staged scheme's
// columns from each tick's record), the summary's figures, and what only a distributed run has
// (completeness, per-hop latencies). No DDS here: the logger converts each sample.
//
// The rebuild (rebuild_run) reads the record once, as sorted streams (RunSource), and keeps only
// a window of it: the plans and state stamps of the last few seconds, a second of pitch for the
// LCO figure, the counters of the summary. What grows with the run is one number per control
// tick for each percentile it reports (solve times, three hop latencies: 4 x 8 bytes per tick,
// about 12 MB for an hour at 100 Hz), and only during the rebuild. The logger's source is its
// SQLite database (services/logger), so nothing of the run is held in memory while it runs;
// RunLog below is the same record in memory, for tests and tools that build a run sample by
// sample.
//
// Everything is bounded by the run's own length: a sample whose seq or tick lies outside the run
// is refused (counted), so no sample, however far in the future, can make the end-of-run work
// longer than the run.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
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

// The rows of a recorded run, as the rebuild reads them.
struct StateRow {
  long seq = -1;
  std::uint64_t publish_ns = 0;
};
struct PlanRow {
  nmpc::Plan p;
  std::uint64_t publish_ns = 0;
};
struct CommandRow {
  scheme::CommandSample c;
  std::uint64_t publish_ns = 0, plan_publish_ns = 0;
};

// One kind of sample, read once.
template <class T>
class Stream {
 public:
  virtual ~Stream() = default;
  virtual bool next(T* out) = 0;
};

// A recorded run. Each stream is sorted by seq (states, truth) or tick (the rest; plans then by
// source), samples of the same key in the order they were received: the rebuild keeps the first
// of each key (a repeat is refused and counted, as are samples outside the run).
class RunSource {
 public:
  virtual ~RunSource() = default;
  virtual std::unique_ptr<Stream<StateRow>> read_states() const = 0;
  virtual std::unique_ptr<Stream<TruthSample>> read_truth() const = 0;
  virtual std::unique_ptr<Stream<PlanRow>> read_plans() const = 0;
  virtual std::unique_ptr<Stream<CommandRow>> read_commands() const = 0;
  virtual std::unique_ptr<Stream<scheme::ResidueSample>> read_residues() const = 0;
  virtual std::unique_ptr<Stream<scheme::BoundSample>> read_bounds() const = 0;
  // The plans of one tick, in plans()'s order: for a command whose plan is older than the
  // rebuild's window (a worker that stopped long ago).
  virtual std::unique_ptr<Stream<PlanRow>> read_plans_of(long tick) const = 0;
  // Samples refused before they reached the source (RunLog's add_*): added to the count.
  virtual std::uint64_t refused_before() const { return 0; }
};

// The columns of the run's trajectory.csv: t,h,alpha,hdot,alphadot,beta,beta_c,gust and, for a
// staged scheme, scheme::tick_columns().
std::vector<std::string> trajectory_columns(const scenario::Scenario& s);

// trajectory.csv row by row, in write_trajectory_csv's format (the distributed run is compared
// to the in-process one byte for byte).
class TrajectoryCsv {
 public:
  TrajectoryCsv(const std::string& path, const std::vector<std::string>& columns);
  ~TrajectoryCsv();
  TrajectoryCsv(const TrajectoryCsv&) = delete;
  TrajectoryCsv& operator=(const TrajectoryCsv&) = delete;
  void row(const std::vector<double>& r);
  void close();  // throws if the file could not be written

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

// compute_metrics() over rows given one at a time, in constant memory (a second of pitch kept for
// the LCO figure); the same figures to the bit.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double limit_deg = 20.0) : limit_deg_(limit_deg) {}
  void add(double t, double h, double alpha);  // [s], [m], [rad]
  Metrics metrics() const;

 private:
  double limit_deg_;
  long n_ = 0;
  double t0_ = 0.0, dt_ = 0.0, t_end_ = 0.0;
  bool first_above_ = false;
  double lo_ = 1e300, hi_ = -1e300, peak_plunge_ = 0.0, above_s_ = 0.0;
  std::vector<std::pair<double, double>> tail_;  // (t [s], alpha [deg]) of the last 2 s or more
  std::size_t tail_start_ = 0;
};

// What the rebuild gives besides the trajectory's rows.
struct RunOutputs {
  // summary_json() of the trajectory plus, for staged schemes, StagedScheme::summarize()'s
  // figures.
  nlohmann::json summary;
  // Sample counts against a full run's, the state seqs missing, and `missing` (truth rows, state
  // seqs, command and residue ticks, the first gaps of the trajectory) with `record_complete`
  // (every truth row and state seq, and the end of the run). With a truth row missing the
  // trajectory's figures in `summary` are null, given under summary["over_gaps"] instead.
  nlohmann::json completeness;
  // {state_to_plan,state_to_command,plan_to_command}.{median,p99,max,n} [ms] from the publish
  // stamps (wall clock of each writer's host).
  nlohmann::json latency_ms;
  double run_wall_s = 0.0;  // [s] first to last state's publication (0 with fewer than two)
  long states = 0;          // distinct state samples of the run
  long rows = 0;            // trajectory rows
};

using RowSink = std::function<void(const std::vector<double>&)>;

// Reads `src` once and calls `row` (may be empty) for each trajectory row in order.
RunOutputs rebuild_run(const scenario::Scenario& s, const RunSource& src, const RowSink& row);

// The record in memory, sample by sample, as the logger receives it (tests, tools).
class RunLog : public RunSource {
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

  // As sim::run returns it for the same scenario (rebuild_run's rows).
  Trajectory trajectory() const;
  // rebuild_run's summary, completeness and latencies (the trajectory is rebuilt for them).
  nlohmann::json summary() const { return rebuild_run(s_, *this, {}).summary; }
  // The same with summary_json()'s figures of `tr`.
  nlohmann::json summary(const Trajectory& tr) const;
  nlohmann::json completeness() const { return rebuild_run(s_, *this, {}).completeness; }
  nlohmann::json latency_ms() const { return rebuild_run(s_, *this, {}).latency_ms; }
  double run_wall_s() const { return rebuild_run(s_, *this, {}).run_wall_s; }

  std::unique_ptr<Stream<StateRow>> read_states() const override;
  std::unique_ptr<Stream<TruthSample>> read_truth() const override;
  std::unique_ptr<Stream<PlanRow>> read_plans() const override;
  std::unique_ptr<Stream<CommandRow>> read_commands() const override;
  std::unique_ptr<Stream<scheme::ResidueSample>> read_residues() const override;
  std::unique_ptr<Stream<scheme::BoundSample>> read_bounds() const override;
  std::unique_ptr<Stream<PlanRow>> read_plans_of(long tick) const override;
  std::uint64_t refused_before() const override { return refused_; }

 private:
  bool in_run_seq(long seq) const { return seq >= 0 && seq <= order_.last_seq(); }
  bool in_run_tick(long tick) const { return tick >= 0 && tick <= order_.last_tick(); }
  bool refuse() {
    ++refused_;
    return false;
  }

  scenario::Scenario s_;
  scheme::TickOrder order_;
  std::map<long, StateRow> states_;    // by seq
  std::map<long, TruthSample> truth_;  // by seq
  // By (tick, source): with a standby worker two plans per tick.
  std::map<std::pair<long, int>, PlanRow> plans_;
  std::map<long, CommandRow> commands_;
  std::map<long, scheme::ResidueSample> residues_;
  std::map<long, scheme::BoundSample> bounds_;
  std::uint64_t refused_ = 0;
};

}  // namespace gustguard::sim
