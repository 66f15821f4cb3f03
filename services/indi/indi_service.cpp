#include "indi_service.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/run/consumer_loop.hpp"
#include "gustguard/dds/run/end_of_run.hpp"

namespace gustguard {

using dds::Clock;
using dds::ServiceState;

IndiService::IndiService(const dds::ServiceOptions& opt, bool waitset,
                         const std::string& journal_dir)
    : dds::ServiceCore("indi", opt.scenario, opt.clock, !waitset),
      closed_loop_(opt.scenario.closed_loop()),
      order_(opt.scenario),
      stage_(closed_loop_ ? scheme::make_indi_stage(opt.scenario) : nullptr),
      node_("indi", opt.domain, opt.clock),
      state_r_(node_.participant(), dds::topic::kState, dds::control_profile(clock_),
               dds::Deadline{clock_ == Clock::kRealtime ? 1.5 * opt.scenario.dt_s : 0.0}),
      // The plan deadline: about 1.5 plan periods, from the scenario (realtime only), declared
      // as the topic's DDS deadline QoS.
      plan_r_(node_.participant(), dds::topic::kPlan, dds::control_profile(clock_),
              dds::Deadline{clock_ == Clock::kRealtime && closed_loop_
                                ? opt.scenario.realtime.plan_deadline_periods *
                                      order_.plan_period_ticks() *
                                      opt.scenario.controller.control_period_s
                                : 0.0,
                            true}),
      cmd_w_(
          node_.participant(), dds::topic::kCommand, dds::data_profile(clock_),
          dds::Deadline{clock_ == Clock::kRealtime ? 1.5 * opt.scenario.controller.control_period_s
                                                   : 0.0}),
      residue_w_(node_.participant(), dds::topic::kResidue, dds::data_profile(clock_)),
      status_w_(dds::make_status_writer<msg::IndiStatus, msg::IndiStatusPubSubType>(node_)),
      board_(node_.participant(), {"plant", "logger"}),
      plans_(scheme::PlanHolder::Options{opt.workers, order_.plan_period_ticks(), 0,
                                         opt.scenario.realtime.latency_compensation}),
      plan_publish_ns_(static_cast<size_t>(std::max(1, opt.workers)), 0),
      plan_receipt_ns_(static_cast<size_t>(std::max(1, opt.workers)), 0),
      workers_(std::max(1, opt.workers)),
      plan_ticks_(static_cast<size_t>(workers_),
                  scheme::TickGate(order_.last_tick(),
                                   2 + std::lround(opt.scenario.realtime.plan_max_age_ms * 1e-3 /
                                                   opt.scenario.controller.control_period_s))),
      state_seqs_(order_.last_seq(), order_.last_seq()),
      plan_writers_(workers_, 0.3, {"nmpc", "standby"}) {
  if (closed_loop_ && s_.uses_estimate()) {
    estimate_w_ = std::make_unique<dds::EstimateWriter>(node_.participant(), dds::topic::kEstimate,
                                                        dds::data_profile(clock_));
  }
  if (closed_loop_) {
    // 30 s of ticks: the journal's thread, at normal priority, may fall that far behind.
    const auto cap = static_cast<std::size_t>(std::ceil(30.0 / s_.controller.control_period_s)) + 1;
    cmd_journal_ = dds::open_journal<msg::Command, msg::CommandPubSubType>(journal_dir, "indi",
                                                                           "command", cap);
    residue_journal_ = dds::open_journal<msg::Residue, msg::ResiduePubSubType>(journal_dir, "indi",
                                                                               "residue", cap);
  }
  dds::serve(node_, state_r_, inline_, m_, [this] {
    take_states();
    step();
  });
  dds::serve(node_, plan_r_, inline_, m_, [this] {
    take_plans();
    step();
  });
  dds::start_node(node_, board_, [this] { publish_status(); });
  spdlog::info("scenario {}: {} scheme, plan every {} ticks, {} clock, {}", s_.name,
               s_.controller.scheme, order_.plan_period_ticks(), dds::to_string(clock_),
               inline_ ? "inline handlers" : "waitset");
}

IndiService::~IndiService() {
  // The handlers use members that go before the readers do.
  state_r_.stop_handler();
  plan_r_.stop_handler();
}

void IndiService::publish_status() {
  std::lock_guard<std::mutex> l(m_);
  const std::uint64_t plan_misses = plan_r_.deadline_misses();
  const std::uint64_t state_misses = state_r_.deadline_misses();
  msg::IndiStatus st;
  auto& h = node_.health();
  h.samples_in = state_r_.taken() + plan_r_.taken();
  h.samples_out =
      cmd_w_.written() + residue_w_.written() + (estimate_w_ ? estimate_w_->written() : 0);
  h.rejected = rejections_.count() + board_.rejected();
  h.deadline_misses = plan_misses + state_misses;
  h.fallbacks = fallback_;
  node_.fill(st.health());
  st.plan_deadline_misses(plan_misses);
  st.shifted_plan_ticks(shifted_);
  st.fallback_ticks(fallback_);
  st.unusable_plans(plans_.unusable());
  st.plan_takeovers(plans_.takeovers());
  st.workers_lost(plans_.sources_lost());
  st.foreign_plans(foreign_plans_);
  status_w_.write(st);
}

bool IndiService::writers_matched() const {
  // command: plant and logger; residue: bound monitor and logger. The state reader must have
  // matched the plant's writer from its own side too: in realtime it is best effort, and a
  // best-effort reader drops what comes before it matched (the plant's start barrier waits for
  // this "ready").
  return cmd_w_.matched() >= 2 && residue_w_.matched() >= 2 && plan_r_.matched() >= workers_ &&
         state_r_.matched() >= 1 && (!estimate_w_ || estimate_w_->matched() >= workers_);
}

void IndiService::take_states() {
  msg::State taken;
  dds::take_admitted_states(rejections_, state_r_, state_writers_, envelope_, state_seqs_, taken,
                            [&](const msg::State& sm) { states_.push_back(sm); });
}

void IndiService::take_plans() {
  msg::Plan taken;
  std::uint64_t rx = 0;
  dds::take_admitted(
      rejections_, plan_r_, plan_writers_, envelope_, taken,
      [&](const msg::Plan& pm) {
        const nmpc::Plan p = dds::to_plan(pm);
        if (p.source >= 0 && p.source < workers_) {
          const long now = expected_seq_ > 0 ? order_.tick_of(expected_seq_ - 1) : -1;
          if (!dds::admit_tick(rejections_, dds::topic::kPlan, pm.hdr().seq(),
                               plan_ticks_[static_cast<size_t>(p.source)], p.tick, now))
            return;
        }
        switch (plans_.offer(p, p.source)) {
          case scheme::PlanOffer::kAccepted:
            plan_publish_ns_[static_cast<size_t>(p.source)] = pm.hdr().publish_ns();
            plan_receipt_ns_[static_cast<size_t>(p.source)] = rx;
            break;
          case scheme::PlanOffer::kUnknownSource:
            if (foreign_plans_++ % 100 == 0) {
              spdlog::warn("plan {} from source {}: this run has {} worker(s): dropped ({} so far)",
                           p.tick, p.source, workers_, foreign_plans_);
            }
            break;
          case scheme::PlanOffer::kUnusable:
            if (plans_.unusable() % 20 == 1) {
              spdlog::warn("plan {}: solve {}: the last usable plan goes on ({} unusable so far)",
                           p.tick, nmpc::to_string(p.status), plans_.unusable());
            }
            break;
          default:
            break;
        }
      },
      &rx);
}

void IndiService::warn_deadline_misses() {
  const std::uint64_t misses = plan_r_.deadline_misses();
  if (misses != last_deadline_misses_) {
    if (last_deadline_misses_ < 10 || misses / 100 != last_deadline_misses_ / 100) {
      spdlog::warn(
          "plan deadline missed ({} so far): shifting the last plan, then the fallback law",
          misses);
    }
    last_deadline_misses_ = misses;
  }
}

bool IndiService::command_tick(long k, long seq) {
  if (clock_ == Clock::kLockstep && order_.worker_solves_at(k)) {
    const int owner = plans_.owner();
    if (!plans_.lockstep_ready(k, dds::wall_ns() * 1e-9)) return false;
    if (plans_.owner() != owner || !plans_.alive(owner)) {
      spdlog::warn("tick {}: worker {} gave no plan: {}", k, owner,
                   plans_.alive(plans_.owner())
                       ? fmt::format("worker {} drives indi", plans_.owner())
                       : std::string("no worker left, the degraded mode until one delivers"));
    }
  }
  const int owner_before = plans_.owner();
  const scheme::PlanUse use = plans_.use(k);
  if (use.source != owner_before) {
    spdlog::warn("tick {}: worker {} drives indi (worker {} fell behind)", k, use.source,
                 owner_before);
  }
  if (use.behind) ++behind_;  // realtime: the worker solved from a later state than this tick's
  if (use.shifted) ++shifted_;
  scheme::ResidueSample r;
  const scheme::CommandSample c =
      stage_->command({k, seq}, use.plan, static_cast<int>(use.age), &r, use.step);
  if (c.fallback && fallback_++ % 100 == 0) {
    spdlog::warn("tick {}: no usable plan (age {} ticks): fallback law ({} ticks so far)", k,
                 use.plan ? use.age : -1, fallback_);
  }
  const msg::State& st = states_.front();
  dds::from_command(c, &cmd_msg_);
  cmd_msg_.plan_publish_ns(use.plan ? plan_publish_ns_[static_cast<size_t>(use.source)] : 0);
  dds::stamp(cmd_msg_.hdr(), seq, k, st.hdr().sim_time_s(), st.hdr().flags());
  if (!cmd_w_.write(cmd_msg_, use.plan ? plan_receipt_ns_[static_cast<size_t>(use.source)] : 0))
    spdlog::warn("command {}: write failed", k);
  if (cmd_journal_) cmd_journal_->push(cmd_msg_);
  dds::from_residue(r, &residue_msg_);
  dds::stamp(residue_msg_.hdr(), seq, k, st.hdr().sim_time_s(), st.hdr().flags());
  if (!residue_w_.write(residue_msg_)) spdlog::warn("residue {}: write failed", k);
  if (residue_journal_) residue_journal_->push(residue_msg_);
  return true;
}

void IndiService::publish_estimate(long k, const msg::State& st) {
  // The worker of the disturbance-aware scheme solves tick k with this (in lockstep it waits for
  // it): sent as soon as sample 10k is filtered, before indi waits for the plan of tick k.
  if (!estimate_w_ || !order_.worker_solves_at(k)) return;
  dds::from_estimate(stage_->estimate({k, st.hdr().seq()}), &estimate_msg_);
  dds::stamp(estimate_msg_.hdr(), st.hdr().seq(), k, st.hdr().sim_time_s(), st.hdr().flags());
  if (!estimate_w_->write(estimate_msg_)) spdlog::warn("estimate {}: write failed", k);
}

bool IndiService::step() {
  while (!states_.empty()) {
    const msg::State& st = states_.front();
    const long seq = st.hdr().seq();
    if (pending_tick_ < 0) {
      if (seq != expected_seq_) {
        gaps_ += static_cast<std::uint64_t>(std::abs(seq - expected_seq_));
        if (clock_ == Clock::kLockstep) {
          spdlog::error("lockstep: state {} while expecting {}", seq, expected_seq_);
        }
      }
      expected_seq_ = seq + 1;
      node_.health().last_seq = seq;
      if (closed_loop_) stage_->on_sample(seq, st.hdr().sim_time_s(), dds::to_state(st));
      if (closed_loop_ && order_.is_tick_sample(seq)) {
        pending_tick_ = order_.tick_of(seq);
        publish_estimate(pending_tick_, st);
      }
    }
    if (pending_tick_ >= 0 && clock_ == Clock::kRealtime &&
        order_.superseded(pending_tick_, states_.back().hdr().seq())) {
      // Realtime and behind: a later tick's sample is already here; its command is the one the
      // plant needs (every sample is still filtered).
      ++skipped_ticks_;
      pending_tick_ = -1;
    }
    if (pending_tick_ >= 0) {
      if (!command_tick(pending_tick_, seq)) return false;
      pending_tick_ = -1;
    }
    if ((st.hdr().flags() & msg::kFlagEndOfRun) && !end_) {
      end_ = true;
      plan_r_.end_deadline_count();
      state_r_.end_deadline_count();
    }
    states_.pop_front();
  }
  return true;
}

int IndiService::run() {
  dds::ConsumerLoop loop;
  loop.take_inputs = [this] {
    warn_deadline_misses();
    if (inline_) return;
    take_states();
    take_plans();
  };
  loop.outputs_matched = [this] { return writers_matched(); };
  // Also with inline handlers: a lockstep wait for a worker that is gone ends by the clock.
  loop.step = [this] {
    std::lock_guard<std::mutex> l(m_);
    step();
    return end_;
  };
  dds::follow_states(loop, state_r_, m_, states_, end_);
  dds::run_consumer(node_, board_, closed_loop_, loop);
  state_r_.stop_handler();
  plan_r_.stop_handler();
  // Everything written must reach the plant, bound monitor and logger before we go.
  dds::wait_for_readers(node_, &board_, dds::kConsumerAckLimit, [this](auto slice) {
    return cmd_w_.wait_acked(slice) && residue_w_.wait_acked(slice) &&
           (!estimate_w_ || estimate_w_->wait_acked(slice));
  });
  spdlog::info(
      "done: {} commands, {} with a shifted plan, {} fallback, {} unusable plans, {} plan "
      "deadline misses, {} state gaps, {} ticks skipped and {} behind the worker (realtime)",
      cmd_w_.written(), shifted_, fallback_, plans_.unusable(), plan_r_.deadline_misses(), gaps_,
      skipped_ticks_, behind_);
  dds::close_journal(cmd_journal_);
  dds::close_journal(residue_journal_);
  node_.set_state(end_ || !closed_loop_ ? ServiceState::kFinished : ServiceState::kFailed);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

}  // namespace gustguard
