#pragma once
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/io/journal.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_core.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/scheme/plan_holder.hpp"
#include "gustguard/scheme/sample_gate.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"

namespace gustguard {

class IndiService : private dds::ServiceCore {
 public:
  // waitset: drain the readers on the service's thread (for comparison).
  // journal_dir (realtime, launch.sh): indi's own record of its commands and residues
  // (dds::Journal), merged by the logger where the network lost them.
  explicit IndiService(const dds::ServiceOptions& opt, bool waitset = false,
                       const std::string& journal_dir = "");
  ~IndiService();
  int run();

 private:
  void take_states();
  void take_plans();
  void warn_deadline_misses();
  // Processes queued states in order; false when it must wait (lockstep: the tick's plan).
  bool step();
  bool command_tick(long k, long seq);
  void publish_estimate(long k, const msg::State& st);
  void publish_status();
  bool writers_matched() const;

  bool closed_loop_;
  scheme::TickOrder order_;
  std::unique_ptr<scheme::IndiStage> stage_;
  dds::Node node_;
  dds::StateReader state_r_;
  dds::PlanReader plan_r_;
  dds::CommandWriter cmd_w_;
  dds::ResidueWriter residue_w_;
  // The disturbance-aware scheme only: the estimate of each solving tick, before its command.
  std::unique_ptr<dds::EstimateWriter> estimate_w_;
  dds::StatusWriter<msg::IndiStatus, msg::IndiStatusPubSubType> status_w_;
  dds::StatusBoard board_;

  // Inline handlers (default): the state and plan readers are drained and the tick computed on
  // Fast DDS's receive threads (two of them when the plan comes over UDP and the state over
  // shared memory); m_ (ServiceCore) guards everything below against them and the status
  // publisher. Off (--waitset): everything on the service's thread, woken by the waitset.
  std::deque<msg::State> states_;
  scheme::PlanHolder plans_;
  std::vector<std::uint64_t> plan_publish_ns_;  // per source: publish stamp of its newest plan
  // Per source: when that plan was taken [ns], sent back as each command's DDS source timestamp
  // (the worker's clock-offset exchange, scheme::ClockOffset).
  std::vector<std::uint64_t> plan_receipt_ns_;
  int workers_ = 1;
  std::uint64_t foreign_plans_ = 0;
  // Plans (per source): ticks of the run, newer than the source's newest, at most the largest
  // lead a worker may solve for beyond indi's own tick. States: seqs of the run, in order.
  std::vector<scheme::TickGate> plan_ticks_;
  scheme::TickGate state_seqs_;
  scheme::WriterGate state_writers_{1, 0.3, {"plant"}},
      plan_writers_;  // plans from a source this run does not have
  long expected_seq_ = 0;
  long pending_tick_ = -1;  // on_sample(10k) done, command k not yet
  bool end_ = false;
  msg::Command cmd_msg_;
  msg::Residue residue_msg_;
  std::unique_ptr<dds::Journal<msg::Command, msg::CommandPubSubType>> cmd_journal_;
  std::unique_ptr<dds::Journal<msg::Residue, msg::ResiduePubSubType>> residue_journal_;
  msg::Estimate estimate_msg_;
  std::uint64_t shifted_ = 0, fallback_ = 0, gaps_ = 0, skipped_ticks_ = 0, behind_ = 0;
  std::uint64_t last_deadline_misses_ = 0;
};

}  // namespace gustguard
