#include "bound_service.hpp"

#include <spdlog/spdlog.h>

namespace gustguard {

using dds::Clock;
using dds::ServiceState;

BoundService::BoundService(const dds::ServiceOptions& opt)
    : s_(opt.scenario),
      clock_(opt.clock),
      closed_loop_(opt.scenario.closed_loop()),
      stage_(closed_loop_ ? scheme::make_bound_stage(opt.scenario) : nullptr),
      node_("bound", opt.domain, opt.clock),
      residue_r_(node_.participant(), dds::topic::kResidue, dds::data_profile(clock_)),
      bound_w_(node_.participant(), dds::topic::kBound, dds::data_profile(clock_)),
      status_w_(dds::make_status_writer<msg::BoundStatus, msg::BoundStatusPubSubType>(node_)),
      board_(node_.participant(), {"plant", "indi"}) {
  if (stage_) wbar_ = stage_->initial();
  node_.attach(residue_r_.condition());
  board_.attach(node_);
  node_.set_status_publisher([this] { publish_status(); });
  dds::set_stop_handler([this] { node_.request_stop(); });
}

void BoundService::publish_status() {
  msg::BoundStatus st;
  auto& h = node_.health();
  h.samples_in = residue_r_.taken();
  h.samples_out = bound_w_.written();
  h.rejected = rejections_.count();
  node_.fill(st.health());
  st.wbar(wbar_);
  st.window_fill(fill_);
  st.invalid_residues(invalid_);
  status_w_.write(st);
}

void BoundService::take_inputs() {
  msg::Residue m;
  while (residue_r_.take(m)) {
    if (!rejections_.accept(dds::topic::kResidue, m.hdr().seq(), dds::check(m))) continue;
    if (m.hdr().flags() & msg::kFlagEndOfRun) end_ = true;
    if (!closed_loop_) continue;
    if (m.hdr().tick() <= last_tick_) continue;  // the window moves forward only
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
  }
}

int BoundService::run() {
  // After a stop request the exit must stay within a second: no long waits for acknowledgments.
  auto ack_wait = [this] {
    return node_.stop_requested() ? std::chrono::milliseconds(150)
                                  : std::chrono::milliseconds(3000);
  };
  node_.publish_status();
  bool ready = false;
  std::uint64_t last_taken = 0;
  auto last_input = std::chrono::steady_clock::now();
  while (node_.wait(std::chrono::milliseconds(100))) {
    take_inputs();
    board_.poll();
    // bound: the NMPC worker (online) and the logger.
    const int want = s_.controller.wbar_online ? 2 : 1;
    if (!ready && (!closed_loop_ || bound_w_.matched() >= want)) {
      ready = true;
      node_.set_state(ServiceState::kReady);
    }
    if (ready && node_.health().state == ServiceState::kReady &&
        board_.at_least("plant", ServiceState::kRunning)) {
      node_.set_state(ServiceState::kRunning);
    }
    if (end_) break;
    // indi says "finished" only after we acknowledged its last residue.
    if (board_.at_least("indi", ServiceState::kFinished)) {
      take_inputs();
      break;
    }
    const auto plant = board_.latest("plant");
    if (plant && plant->service_state() == static_cast<uint16_t>(ServiceState::kFailed)) {
      spdlog::warn("the plant failed: stopping");
      break;
    }
    if (!closed_loop_ && board_.at_least("plant", ServiceState::kFinished)) break;
    if (residue_r_.taken() != last_taken) {
      last_taken = residue_r_.taken();
      last_input = std::chrono::steady_clock::now();
    } else if (board_.at_least("plant", ServiceState::kFinished) &&
               std::chrono::steady_clock::now() - last_input > std::chrono::seconds(3)) {
      spdlog::warn("the plant finished and indi sent nothing more for 3 s: stopping");
      break;
    }
  }
  bound_w_.wait_acked(ack_wait());
  spdlog::info("done: {} residues, {} invalid, {} bounds, last wbar {:.4g} rad/s^2",
               residue_r_.taken(), invalid_, bound_w_.written(), wbar_);
  node_.set_state(ServiceState::kFinished);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

}  // namespace gustguard
