#pragma once
// The run as log.db holds it, for the rebuild of its outputs (sim::rebuild_run): each stream an
// SQL query over one table, the samples validation accepted, sorted by seq or tick and then by
// rowid (the order of receipt). SQLite sorts on disk beyond its cache, so the rebuild of a run of
// any length reads it back in the memory of a few seconds of it.
#include <memory>

#include "gustguard/sim/run_log.hpp"
#include "sqlite_store.hpp"

namespace gustguard::logger {

class DbRunSource : public sim::RunSource {
 public:
  explicit DbRunSource(Db& db) : db_(db) {}
  std::unique_ptr<sim::Stream<sim::StateRow>> read_states() const override;
  std::unique_ptr<sim::Stream<sim::TruthSample>> read_truth() const override;
  std::unique_ptr<sim::Stream<sim::PlanRow>> read_plans() const override;
  std::unique_ptr<sim::Stream<sim::CommandRow>> read_commands() const override;
  std::unique_ptr<sim::Stream<scheme::ResidueSample>> read_residues() const override;
  std::unique_ptr<sim::Stream<scheme::BoundSample>> read_bounds() const override;
  std::unique_ptr<sim::Stream<sim::PlanRow>> read_plans_of(long tick) const override;

 private:
  Db& db_;
};

// The scenario as the run was: an until_stopped run ends where the plant ended it (the sample
// flagged as the run's last; without one, the newest truth recorded), so its outputs expect
// samples up to there. Any other run is returned as it is.
scenario::Scenario as_recorded(Db& db, const scenario::Scenario& s);

}  // namespace gustguard::logger
