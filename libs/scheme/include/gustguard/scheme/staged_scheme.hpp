#pragma once
// The closed-loop schemes (nmpc, robust_nmpc, indi_robust_nmpc) as the three stages wired in
// the lockstep order of architecture.md: NMPC worker (on its ticks) -> INDI (command, residue) ->
// bound monitor. The DDS services run the same stages; this class is the in-process wiring.
#include <memory>
#include <vector>

#include "gustguard/scheme/control_scheme.hpp"
#include "gustguard/scheme/stages.hpp"

namespace gustguard::scheme {

// What one tick did, kept for the run's analysis (offline identification, figures).
struct TickRecord {
  long tick = 0;
  long seq = 0;
  bool solved = false;     // a new plan was solved on this tick
  long plan_tick = -1;     // tick of the plan in use
  int plan_age = 0;        // [ticks]
  double wbar_used = 0.0;  // [rad/s^2] bound the plan in use was solved with
  double bound_out = 0.0;  // [rad/s^2] online bound published on this tick
  CommandSample command;
  ResidueSample residue;
  nmpc::SolveStatus status = nmpc::SolveStatus::kNotSolved;
  int iterations = 0;
  double solve_ms = 0.0;                      // [ms] this tick's solve (0 when none)
  double alpha_pred_1 = 0.0;                  // [rad] the plan's pitch for this tick's end
  double alpha_lo_1 = 0.0, alpha_hi_1 = 0.0;  // [rad] tightened bound at that step
  double slack_1 = 0.0;                       // [rad]
  double max_slack = 0.0;                     // [rad] largest slack of the plan in use
};

class StagedScheme final : public ControlScheme {
 public:
  explicit StagedScheme(const scenario::Scenario& s);
  // Stages supplied by the caller (tests, alternative stages).
  StagedScheme(const scenario::Scenario& s, std::unique_ptr<NmpcStage> nmpc,
               std::unique_ptr<IndiStage> indi, std::unique_ptr<BoundStage> bound);

  std::string name() const override { return name_; }
  void on_sample(long seq, double t, const model::State& measured) override;
  TickOutput on_tick(long k, long seq, double t) override;
  std::vector<std::string> columns() const override;
  void values(std::vector<double>* out) const override;
  void summarize(nlohmann::json* summary) const override;

  const std::vector<TickRecord>& ticks() const { return ticks_; }
  // Predicted pitch of every plan solved, x*_i[alpha] for i = 0..N, by the tick it was solved on.
  struct PlanPrediction {
    long tick;
    int horizon;
    std::vector<double> alpha;  // [rad] size N + 1
  };
  const std::vector<PlanPrediction>& predictions() const { return predictions_; }

 private:
  std::string name_;
  long samples_per_tick_;
  bool online_;
  double wbar_offline_;
  std::unique_ptr<NmpcStage> nmpc_;
  std::unique_ptr<IndiStage> indi_;
  std::unique_ptr<BoundStage> bound_;
  model::State latest_{model::State::Zero()};
  double bound_prev_ = 0.0;
  nmpc::Plan plan_;
  bool have_plan_ = false;
  std::vector<TickRecord> ticks_;
  std::vector<PlanPrediction> predictions_;
};

}  // namespace gustguard::scheme
