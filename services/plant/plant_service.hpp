#pragma once
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/io/journal.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/scheme/command_hold.hpp"
#include "gustguard/scheme/sample_gate.hpp"
#include "gustguard/scheme/tick_order.hpp"
#include "gustguard/sim/plant.hpp"

namespace gustguard {

class PlantService {
 public:
  struct Options {
    std::vector<std::string> expect;  // empty: from the scheme
    double start_timeout_s = 30.0;
    double tick_timeout_s = 10.0;
    std::string journal_dir;  // empty: no journal (dds::Journal)
  };
  PlantService(const dds::ServiceOptions& opt, const Options& po);
  int run();  // exit code

 private:
  bool start_barrier();
  int run_lockstep();
  int run_realtime();
  void publish_state(long i, std::uint32_t flags);
  void publish_truth(long i, const scheme::CommandHold::Applied& a, std::uint32_t flags);
  void fill_truth(long i, const scheme::CommandHold::Applied& a, std::uint32_t flags);
  void flush_truth();
  void take_commands();
  void publish_status();
  void finish();

  const scenario::Scenario& s_;
  // What a sample of this run may say (dds::check; docs/architecture.md, "Validation").
  const dds::Envelope envelope_ = dds::envelope_of(s_);
  dds::Clock clock_;
  Options po_;
  bool closed_loop_;
  scheme::TickOrder order_;
  sim::Plant plant_;
  dds::Node node_;
  dds::StateWriter state_w_;
  dds::TruthWriter truth_w_;
  dds::CommandReader cmd_r_;
  dds::StatusWriter<msg::PlantStatus, msg::PlantStatusPubSubType> status_w_;
  std::unique_ptr<dds::StatusBoard> board_;
  dds::Rejections rejections_{"plant"};

  msg::State state_msg_;
  msg::Truth truth_msg_;
  std::vector<msg::Truth> pending_truth_;  // lockstep: the last tick's, written at the next tick
  msg::Command cmd_msg_;
  scheme::CommandHold hold_;
  // Commands: ticks of the run, newer than the newest, never beyond the plant's own tick.
  scheme::TickGate cmd_ticks_;
  scheme::WriterGate cmd_writers_{1, 0.3, {"indi"}};  // indi's command writer
  long tick_now_ = -1;                                // the tick of the newest state published
  std::atomic<bool> end_requested_{false};            // until_stopped: end at the next tick
  std::uint64_t overruns_ = 0;
  double run_wall_s_ = 0.0;
  // What the plant wrote, whatever the network delivered (--journal; dds::Journal).
  std::unique_ptr<dds::Journal<msg::State, msg::StatePubSubType>> state_journal_;
  std::unique_ptr<dds::Journal<msg::Truth, msg::TruthPubSubType>> truth_journal_;
  void close_journals();
};

}  // namespace gustguard
