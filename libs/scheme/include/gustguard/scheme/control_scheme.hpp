#pragma once
// One control tick of a scheme: what happens between a state sample and a flap command. The
// in-process runner and the DDS services drive the very same objects.
//
// Order within tick k (architecture.md, "One control tick"): the scheme has seen every measured
// sample up to seq 10k through on_sample(); on_tick(k) returns the command the plant holds over
// samples 10k+1 .. 10k+10.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/model/types.hpp"
#include "gustguard/scenario/scenario.hpp"
#include "gustguard/scheme/tick_time.hpp"

namespace gustguard::scheme {

struct TickOutput {
  double beta_c = 0.0;  // [rad] flap command for the next control period
};

class ControlScheme {
 public:
  virtual ~ControlScheme() = default;
  virtual std::string name() const = 0;
  // Every 1 kHz measured sample (seq 0 is the initial state).
  virtual void on_sample(long seq, double t, const model::State& measured) = 0;
  // Tick k, at sample seq = k * ticks_per_period.
  virtual TickOutput on_tick(const TickTime& at) = 0;
  // Extra trajectory.csv columns and this tick's values for them (held over the tick's rows).
  virtual std::vector<std::string> columns() const { return {}; }
  virtual void values(std::vector<double>* out) const { out->clear(); }
  // Adds the scheme's own figures to summary.json at the end of a run.
  virtual void summarize(nlohmann::json* /*summary*/) const {}
};

// No controller: beta_c = 0.
class OpenLoop final : public ControlScheme {
 public:
  std::string name() const override { return "open_loop"; }
  void on_sample(long, double, const model::State&) override {}
  TickOutput on_tick(const TickTime&) override { return {}; }
};

// Builds the scheme named by scenario.controller.scheme.
std::unique_ptr<ControlScheme> make_scheme(const scenario::Scenario& s);

}  // namespace gustguard::scheme
