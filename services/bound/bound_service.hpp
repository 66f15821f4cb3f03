#pragma once
#include <memory>
#include <mutex>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_core.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/scheme/sample_gate.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard/scheme/tick_order.hpp"

namespace gustguard {

class BoundService : private dds::ServiceCore {
 public:
  // waitset: drain the residue reader on the service's thread (for comparison).
  explicit BoundService(const dds::ServiceOptions& opt, bool waitset = false);
  ~BoundService();
  int run();

 private:
  void take_inputs();
  void publish_status();

  bool closed_loop_;
  std::unique_ptr<scheme::BoundStage> stage_;
  dds::Node node_;
  dds::ResidueReader residue_r_;
  dds::BoundWriter bound_w_;
  dds::StatusWriter<msg::BoundStatus, msg::BoundStatusPubSubType> status_w_;
  dds::StatusBoard board_;
  // Inline (default): residues are taken and the bound written on Fast DDS's receive thread
  // (architecture.md, "Inline handlers"); m_ (ServiceCore) guards what follows against it and the
  // status.
  int workers_;  // NMPC workers reading the bound (2 with a standby)
  msg::Bound bound_msg_;
  double wbar_ = 0.0;
  long fill_ = 0;
  long last_tick_ = -1;
  bool end_ = false;
  std::uint64_t invalid_ = 0;
  // Residues: ticks of the run, each newer than the last (the monitor has no clock of its own).
  scheme::TickGate residue_ticks_;
  scheme::WriterGate residue_writers_{1, 0.3, {"indi"}};
};

}  // namespace gustguard
