#include "bound_service.hpp"

#include <spdlog/spdlog.h>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/run/consumer_loop.hpp"
#include "gustguard/dds/run/end_of_run.hpp"

namespace gustguard {

using dds::Clock;
using dds::ServiceState;

BoundService::BoundService(const dds::ServiceOptions& opt, bool waitset)
    : dds::ServiceCore("bound", opt.scenario, opt.clock, !waitset),
      closed_loop_(opt.scenario.closed_loop()),
      stage_(closed_loop_ ? scheme::make_bound_stage(opt.scenario) : nullptr),
      node_("bound", opt.domain, opt.clock),
      residue_r_(node_.participant(), dds::topic::kResidue, dds::data_profile(clock_)),
      bound_w_(node_.participant(), dds::topic::kBound, dds::data_profile(clock_)),
      status_w_(dds::make_status_writer<msg::BoundStatus, msg::BoundStatusPubSubType>(node_)),
      board_(node_.participant(), {"plant", "indi", "logger"}),
      workers_(opt.workers),
      residue_ticks_(scheme::TickOrder(opt.scenario).last_tick(),
                     scheme::TickOrder(opt.scenario).last_tick()) {
  if (stage_) wbar_ = stage_->initial();
  dds::serve(node_, residue_r_, inline_, m_, [this] { take_inputs(); });
  dds::start_node(node_, board_, [this] { publish_status(); });
}

BoundService::~BoundService() { residue_r_.stop_handler(); }

void BoundService::publish_status() {
  std::lock_guard<std::mutex> l(m_);
  msg::BoundStatus st;
  auto& h = node_.health();
  h.samples_in = residue_r_.taken();
  h.samples_out = bound_w_.written();
  h.rejected = rejections_.count() + board_.rejected();
  node_.fill(st.health());
  st.wbar(wbar_);
  st.window_fill(fill_);
  st.invalid_residues(invalid_);
  status_w_.write(st);
}

void BoundService::take_inputs() {
  const auto fold_residue = [&](const msg::Residue& m) {
    if (m.hdr().flags() & msg::kFlagEndOfRun) end_ = true;
    if (!closed_loop_) return;
    // The window moves forward only, within the run.
    if (!dds::admit_tick(rejections_, dds::topic::kResidue, m.hdr().seq(), residue_ticks_,
                         m.hdr().tick(), -1))
      return;
    last_tick_ = m.hdr().tick();
    const scheme::ResidueSample r = dds::to_residue(m);
    if (!r.valid) ++invalid_;
    const scheme::BoundSample b = stage_->on_residue(r);
    wbar_ = b.wbar;
    fill_ = b.window_fill;
    dds::from_bound(b, &bound_msg_);
    dds::stamp(bound_msg_.hdr(), m.hdr().seq(), m.hdr().tick(), m.hdr().sim_time_s(),
               m.hdr().flags());
    if (!bound_w_.write(bound_msg_)) spdlog::warn("bound {}: write failed", b.tick);
    node_.health().last_seq = m.hdr().seq();
  };
  msg::Residue taken;
  dds::take_admitted(rejections_, residue_r_, residue_writers_, envelope_, taken, fold_residue);
}

int BoundService::run() {
  dds::ConsumerLoop loop;
  loop.take_inputs = [this] {
    if (!inline_) take_inputs();
  };
  // bound: every NMPC worker (each has a bound reader, online or not) and the logger. Waiting for
  // the workers alone would let the first bounds go before the logger's reader matched.
  loop.outputs_matched = [this] { return bound_w_.matched() >= 1 + workers_; };
  loop.step = [this] {
    {
      std::lock_guard<std::mutex> l(m_);
      if (end_) return true;
    }
    // indi says "finished" only after we acknowledged its last residue; it may still wait for
    // the handler (stopped first: never call into the reader while holding m_).
    if (board_.at_least("indi", ServiceState::kFinished)) {
      residue_r_.stop_handler();
      take_inputs();
      return true;
    }
    return false;
  };
  loop.inputs_taken = [this] { return residue_r_.taken(); };
  loop.end_grace = std::chrono::seconds(3);
  loop.end_missing_message = "the plant finished and indi sent nothing more for 3 s";
  dds::run_consumer(node_, board_, closed_loop_, loop);
  residue_r_.stop_handler();
  dds::wait_for_readers(node_, &board_, dds::kConsumerAckLimit,
                        [this](auto slice) { return bound_w_.wait_acked(slice); });
  spdlog::info("done: {} residues, {} invalid, {} bounds, last wbar {:.4g} rad/s^2",
               residue_r_.taken(), invalid_, bound_w_.written(), wbar_);
  node_.set_state(ServiceState::kFinished);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

}  // namespace gustguard
