#pragma once
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <mutex>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/io/journal.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/scheme/bound_choice.hpp"
#include "gustguard/scheme/clock_offset.hpp"
#include "gustguard/scheme/estimate_choice.hpp"
#include "gustguard/scheme/latency_compensator.hpp"
#include "gustguard/scheme/report_wait.hpp"
#include "gustguard/scheme/sample_gate.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"

namespace gustguard {

class NmpcService {
 public:
  // all_states: subscribe to every state sample (unfiltered), for comparison.
  // waitset: no inline handlers in lockstep either (for comparison).
  // standby: the service 'standby', plan source 1 (docs/architecture.md, "Standby worker").
  // journal_dir (realtime, launch.sh): the worker's own record of its plans (dds::Journal,
  // DIR/<service>.plan.journal), merged by the logger where the network lost them.
  NmpcService(const dds::ServiceOptions& opt, bool all_states = false, bool waitset = false,
              bool standby = false, const std::string& journal_dir = "");
  ~NmpcService();
  int run();

 private:
  void take_states();
  void take_bounds();
  void take_estimates();
  void take_reports();   // preview_nmpc: the gust sensor's
  void take_commands();  // realtime with latency compensation: the delay of each plan
  bool step();           // false: waiting (lockstep: the bound of the tick before)
  void publish_status();
  void hold_until_phase(std::uint64_t state_publish_ns);
  void log_offset(const char* when);

  const scenario::Scenario& s_;
  // What a sample of this run may say (dds::check; docs/architecture.md, "Validation").
  const dds::Envelope envelope_ = dds::envelope_of(s_);
  dds::Clock clock_;
  bool closed_loop_;
  scheme::TickOrder order_;
  std::unique_ptr<scheme::NmpcStage> stage_;
  dds::Node node_;
  dds::StateReader state_r_;
  dds::BoundReader bound_r_;
  dds::PlanWriter plan_w_;
  dds::StatusWriter<msg::NmpcStatus, msg::NmpcStatusPubSubType> status_w_;
  dds::StatusBoard board_;
  dds::Rejections rejections_{"nmpc"};

  // Lockstep (unless --waitset): the state and bound readers are drained and the solve run on
  // Fast DDS's receive thread (architecture.md, "Inline handlers"); m_ guards what follows against
  // it and the status publisher. Realtime: the waitset (a solve there may wait for its phase).
  bool inline_;
  std::mutex m_;
  std::deque<msg::State> states_;
  scheme::BoundChoice bounds_;
  // The disturbance-aware scheme only: indi's estimates (scheme::EstimateChoice).
  std::unique_ptr<dds::EstimateReader> estimate_r_;
  scheme::EstimateChoice estimates_;
  // preview_nmpc only: the gust sensor's reports (gustguard-gustsensor), in sample order, given
  // to the stage up to the sample each solve starts from (as the in-process runner gives them).
  // Lockstep waits for the newest report the sensor makes up to that sample (`sensor_` knows
  // which) while the sensor's writer is matched, for at most scheme::ReportWait's patience; a
  // lost sensor leaves the worker to the decay law (Plan::preview_steps 0, counted) until it
  // reports again.
  std::unique_ptr<dds::GustReportReader> report_r_;
  std::unique_ptr<model::GustSensor> sensor_;
  std::deque<model::GustMeasurement> reports_;
  long report_newest_ = 0;  // sample of the newest report taken (sensor_->first_sample() - 1: none)
  std::uint64_t preview_fallbacks_ = 0;  // solves without a fresh preview
  scheme::ReportWait report_wait_;
  scheme::WriterGate report_writers_{1, 0.3, {"gustsensor"}};
  // Realtime with realtime.latency_compensation: the commands tell how late plans arrive.
  // Realtime: the commands also close the clock-offset exchange (scheme::ClockOffset).
  std::unique_ptr<dds::CommandReader> cmd_r_;
  bool compensate_ = false;  // realtime.latency_compensation
  scheme::LatencyCompensator compensator_;
  // The offset of this host's clock to the plant's host's (ours minus theirs), from each plan's
  // round trip: the state's stamp t1 and the worker's take t2 (rx_ by the state's seq), its plan
  // published at t3 (sent_ by t3), indi's take t4 in the command's source timestamp.
  scheme::ClockOffset offset_;
  struct Sent {
    std::uint64_t t1 = 0, t2 = 0, t3 = 0;
  };
  std::array<std::pair<long long, std::uint64_t>, 64> rx_{};  // (seq, t2) by seq
  std::array<Sent, 64> sent_{};
  size_t sent_next_ = 0;
  long offset_logged_ = 0;
  nmpc::Plan last_plan_;  // the newest usable plan published, for the prediction
  bool have_last_plan_ = false;
  long lead_ticks_ = 0;
  int source_ = 0;
  // States: seqs of the run, in order. Bounds: ticks of the run, in order (a standby may lag
  // its bounds by many ticks: no distance to its own progress).
  scheme::TickGate state_seqs_, bound_ticks_, estimate_ticks_;
  scheme::WriterGate state_writers_{1, 0.3, {"plant"}}, bound_writers_{1, 0.3, {"bound"}},
      estimate_writers_{1, 0.3, {"indi"}};
  bool end_ = false;
  msg::Plan plan_msg_;
  std::unique_ptr<dds::Journal<msg::Plan, msg::PlanPubSubType>> plan_journal_;
  std::uint64_t solves_ = 0, failures_ = 0, skipped_ = 0;
  double solve_ms_last_ = 0.0, solve_ms_max_ = 0.0;
};

}  // namespace gustguard
