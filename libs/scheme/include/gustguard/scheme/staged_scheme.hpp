#pragma once
// The closed-loop schemes (nmpc, robust_nmpc, indi_robust_nmpc) as the three stages wired in
// the lockstep order of architecture.md: NMPC worker (on its ticks) -> INDI (command, residue) ->
// bound monitor. The DDS services run the same stages; this class is the in-process wiring.
#include <functional>
#include <memory>
#include <vector>

#include "gustguard/scheme/bound_choice.hpp"
#include "gustguard/scheme/control_scheme.hpp"
#include "gustguard/scheme/plan_holder.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"
#include "gustguard/scheme/tick_record.hpp"

namespace gustguard::scheme {

class StagedScheme final : public ControlScheme {
 public:
  explicit StagedScheme(const scenario::Scenario& s);
  // Stages supplied by the caller (tests, alternative stages).
  StagedScheme(const scenario::Scenario& s, std::unique_ptr<NmpcStage> nmpc,
               std::unique_ptr<IndiStage> indi, std::unique_ptr<BoundStage> bound);

  std::string name() const override { return name_; }
  void on_sample(long seq, double t, const model::State& measured) override;
  TickOutput on_tick(const TickTime& at) override;
  std::vector<std::string> columns() const override;
  void values(std::vector<double>* out) const override;
  void summarize(nlohmann::json* summary) const override;

  const std::vector<TickRecord>& ticks() const { return ticks_; }
  // Called at the end of every tick with its record and the plan solved on it (null: none), for
  // callers that want every sample of the tick (tests rebuilding a run as its logger would).
  using TickObserver = std::function<void(const TickRecord&, const nmpc::Plan* solved)>;
  void set_tick_observer(TickObserver f) { observer_ = std::move(f); }
  // Predicted pitch of every plan solved, x*_i[alpha] for i = 0..N, by the tick it was solved on.
  struct PlanPrediction {
    long tick;
    int horizon;
    std::vector<double> alpha;  // [rad] size N + 1
  };
  const std::vector<PlanPrediction>& predictions() const { return predictions_; }

 private:
  std::string name_;
  TickOrder order_;
  double wbar_offline_;
  std::unique_ptr<NmpcStage> nmpc_;
  std::unique_ptr<IndiStage> indi_;
  std::unique_ptr<BoundStage> bound_;
  model::State latest_{model::State::Zero()};
  BoundChoice bounds_;
  PlanHolder plans_;
  std::vector<TickRecord> ticks_;
  std::vector<PlanPrediction> predictions_;
  TickObserver observer_;
  // sensors.gust_preview: the gust sensor, stepped on every sample as gustguard-gustsensor is on
  // every state sample; its reports go to the worker before the tick's solve.
  std::unique_ptr<model::GustSensor> gust_sensor_;
};

}  // namespace gustguard::scheme
