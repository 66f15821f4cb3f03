#include "nmpc_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/run/consumer_loop.hpp"
#include "gustguard/dds/run/end_of_run.hpp"

namespace gustguard {

using dds::Clock;
using dds::ServiceState;

NmpcService::NmpcService(const dds::ServiceOptions& opt, bool all_states, bool waitset,
                         bool standby, const std::string& journal_dir)
    : s_(opt.scenario),
      clock_(opt.clock),
      closed_loop_(opt.scenario.closed_loop()),
      order_(opt.scenario),
      // Configure before any DDS entity: the solver allocates everything up front.
      // Realtime: a solve budget (realtime.solve_budget_ms per 10 ms of plan period), so that a
      // long gust-phase solve is published on time as unusable instead of missing its deadline.
      stage_(closed_loop_ ? scheme::make_nmpc_stage(
                                opt.scenario, opt.clock == Clock::kRealtime
                                                  ? opt.scenario.realtime.solve_budget_ms *
                                                        opt.scenario.controller.nmpc_period_ticks
                                                  : 0.0)
                          : nullptr),
      node_(standby ? "standby" : "nmpc", opt.domain, opt.clock),
      // Only the samples the worker solves from: sample 10k of every solving tick k (and the
      // end-of-run marker), filtered on the plant's side (sample_filter.hpp).
      state_r_(
          node_.participant(), dds::topic::kState, dds::control_profile(clock_), {},
          closed_loop_ && !all_states ? order_.samples_per_tick() * order_.plan_period_ticks() : 1),
      bound_r_(node_.participant(), dds::topic::kBound, dds::control_profile(clock_)),
      // The plan topic's deadline, declared as its DDS deadline QoS (as indi requests it).
      plan_w_(node_.participant(), dds::topic::kPlan, dds::data_profile(clock_),
              dds::Deadline{clock_ == Clock::kRealtime && closed_loop_
                                ? opt.scenario.realtime.plan_deadline_periods *
                                      opt.scenario.controller.nmpc_period_ticks *
                                      opt.scenario.controller.control_period_s
                                : 0.0,
                            true}),
      status_w_(dds::make_status_writer<msg::NmpcStatus, msg::NmpcStatusPubSubType>(node_)),
      board_(node_.participant(), {"plant", "logger"}),
      inline_(opt.clock == Clock::kLockstep && !waitset),
      bounds_(opt.scenario),
      compensator_(opt.scenario),
      source_(standby ? 1 : 0),
      state_seqs_(order_.last_seq(), order_.last_seq()),
      bound_ticks_(order_.last_tick(), order_.last_tick()),
      estimate_ticks_(order_.last_tick(), order_.last_tick()) {
  if (closed_loop_ && s_.uses_estimate()) {
    estimate_r_ = std::make_unique<dds::EstimateReader>(node_.participant(), dds::topic::kEstimate,
                                                        dds::control_profile(clock_));
  }
  if (closed_loop_ && s_.sensors.gust_preview.on &&
      s_.controller.nmpc.disturbance_law == "preview") {
    report_r_ = std::make_unique<dds::GustReportReader>(
        node_.participant(), dds::topic::kGustReport, dds::control_profile(clock_));
    sensor_ =
        std::make_unique<model::GustSensor>(scenario::gust_sensor_config(s_), s_.gust, s_.dt_s);
    report_newest_ = sensor_->first_sample() - 1;
  }
  // Realtime: the commands tell how late plans arrive (latency compensation) and close the
  // clock-offset exchange.
  compensate_ = closed_loop_ && clock_ == Clock::kRealtime && s_.realtime.latency_compensation;
  if (closed_loop_ && clock_ == Clock::kRealtime) {
    cmd_r_ = std::make_unique<dds::CommandReader>(node_.participant(), dds::topic::kCommand,
                                                  dds::control_profile(clock_));
    node_.attach(cmd_r_->condition());
  }
  if (stage_ && clock_ == Clock::kRealtime) {
    // The first solve of a process pays for first-touch page faults and allocations (about 10
    // ms here): pay it before the run, from the state the run starts in.
    stage_->warm_up(model::State::Zero(), bounds_.for_solve(0));
  }
  dds::serve(node_, state_r_, inline_, m_, [this] {
    take_states();
    step();
  });
  dds::serve(node_, bound_r_, inline_, m_, [this] {
    take_bounds();
    step();
  });
  if (estimate_r_) {
    dds::serve(node_, *estimate_r_, inline_, m_, [this] {
      take_estimates();
      step();
    });
  }
  if (report_r_) {
    dds::serve(node_, *report_r_, inline_, m_, [this] {
      take_reports();
      step();
    });
  }
  if (closed_loop_) {
    // 30 s of plans: the journal's thread, at normal priority, may fall that far behind.
    const auto cap = static_cast<std::size_t>(std::ceil(
                         30.0 / (s_.controller.control_period_s * order_.plan_period_ticks()))) +
                     1;
    plan_journal_ = dds::open_journal<msg::Plan, msg::PlanPubSubType>(
        journal_dir, standby ? "standby" : "nmpc", "plan", cap);
  }
  board_.attach(node_);
  node_.set_status_publisher([this] { publish_status(); });
  dds::set_stop_handler([this] { node_.request_stop(); });
  spdlog::info(
      "scenario {}: {} scheme, solves every {} ticks, wbar {}, {} clock", s_.name,
      s_.controller.scheme, s_.controller.nmpc_period_ticks,
      s_.controller.wbar_online ? std::string("online") : std::to_string(s_.controller.wbar),
      dds::to_string(clock_));
  if (inline_) spdlog::info("lockstep: inline handlers");
}

NmpcService::~NmpcService() {
  // The handlers use members that go before the readers do.
  state_r_.stop_handler();
  bound_r_.stop_handler();
  if (estimate_r_) estimate_r_->stop_handler();
  if (report_r_) report_r_->stop_handler();
}

void NmpcService::publish_status() {
  std::lock_guard<std::mutex> l(m_);
  msg::NmpcStatus st;
  auto& h = node_.health();
  h.samples_in = state_r_.taken() + bound_r_.taken() + (estimate_r_ ? estimate_r_->taken() : 0) +
                 (report_r_ ? report_r_->taken() : 0);
  h.samples_out = plan_w_.written();
  h.rejected = rejections_.count() + board_.rejected();
  h.deadline_misses = plan_w_.deadline_misses();
  h.fallbacks = failures_;
  node_.fill(st.health());
  st.solves(solves_);
  st.failures(failures_);
  st.skipped_ticks(skipped_);
  st.solve_ms_last(solve_ms_last_);
  st.solve_ms_max(solve_ms_max_);
  // The logger on the plant's host puts A's and B's stamps of a hop on one clock with it.
  st.clock_offset_ms(offset_.offset_ns() * 1e-6);
  st.clock_offset_uncertainty_ms(offset_.uncertainty_ns() * 1e-6);
  st.clock_exchanges(static_cast<std::uint64_t>(offset_.exchanges()));
  status_w_.write(st);
}

void NmpcService::take_states() {
  msg::State taken;
  std::uint64_t rx = 0;
  dds::take_admitted_states(
      rejections_, state_r_, state_writers_, envelope_, state_seqs_, taken,
      [&](const msg::State& sm) {
        if (sm.hdr().flags() & msg::kFlagEndOfRun) end_ = true;
        if (!closed_loop_) return;
        // Only the samples of the worker's own ticks matter.
        const long seq = sm.hdr().seq();
        if (order_.is_tick_sample(seq) && order_.worker_solves_at(order_.tick_of(seq))) {
          rx_[static_cast<size_t>(order_.tick_of(seq)) % rx_.size()] = {seq, rx};
          states_.push_back(sm);
        }
      },
      &rx);
}

void NmpcService::take_bounds() {
  msg::Bound taken;
  dds::take_admitted_ticks(
      rejections_, bound_r_, bound_writers_, envelope_, bound_ticks_, -1, taken,
      [&](const msg::Bound& bm) { bounds_.offer(bm.hdr().tick(), bm.wbar()); });
}

void NmpcService::take_estimates() {
  if (!estimate_r_) return;
  msg::Estimate taken;
  dds::take_admitted_ticks(
      rejections_, *estimate_r_, estimate_writers_, envelope_, estimate_ticks_, -1, taken,
      [&](const msg::Estimate& em) { estimates_.offer(dds::to_estimate(em)); });
}

void NmpcService::take_reports() {
  if (!report_r_) return;
  msg::GustReport taken;
  dds::take_admitted(
      rejections_, *report_r_, report_writers_, envelope_, taken, [&](const msg::GustReport& gm) {
        // The sensor reports each sample once, in order: an older or repeated one is not news.
        if (gm.sample() <= report_newest_) {
          rejections_.accept(dds::topic::kGustReport, gm.hdr().seq(),
                             fmt::format("sample {} not after the newest report's {}", gm.sample(),
                                         report_newest_));
          return;
        }
        report_newest_ = static_cast<long>(gm.sample());
        reports_.push_back(dds::to_gust_report(gm));
        if (report_wait_.on_report())
          spdlog::info("gust sensor reports again (sample {})", report_newest_);
      });
}

void NmpcService::take_commands() {
  if (!cmd_r_) return;
  msg::Command cm;
  std::uint64_t t4 = 0;
  while (cmd_r_->take(cm, nullptr, nullptr, &t4)) {
    if (!rejections_.accept(dds::topic::kCommand, cm.hdr().seq(), dds::check(cm, envelope_)))
      continue;
    // Only this worker's plans tell its delay (the other worker's arrive on another path).
    if (cm.plan_source() != source_) continue;
    if (compensate_) compensator_.used(cm.plan_tick(), cm.hdr().tick());
    // The first command of each plan of ours closes that plan's exchange.
    const std::uint64_t t3 = cm.plan_publish_ns();
    if (t3 == 0 || t4 == 0) continue;
    for (Sent& e : sent_) {
      if (e.t3 != t3) continue;
      offset_.exchange(e.t1, e.t2, e.t3, t4);
      e = Sent{};
      break;
    }
  }
  if (offset_.exchanges() >= 100 && offset_logged_ == 0) log_offset("after 100 plans");
}

bool NmpcService::step() {
  while (!states_.empty()) {
    if (clock_ == Clock::kRealtime && states_.size() > 1) {
      // Behind the wall clock: solve from the newest tick only.
      skipped_ += states_.size() - 1;
      states_.erase(states_.begin(), states_.end() - 1);
    }
    const msg::State& st = states_.front();
    const long seq = st.hdr().seq();
    const long k = order_.tick_of(seq);
    // Lockstep: the bound of tick k-1 first.
    if (clock_ == Clock::kLockstep && !order_.worker_may_solve(k, bounds_.newest_tick())) {
      return false;
    }
    // Lockstep, disturbance-aware: indi's estimate of tick k too.
    if (clock_ == Clock::kLockstep && estimate_r_ && !estimates_.ready(k)) return false;
    // Lockstep, preview: every report the sensor makes up to sample seq, while it is there
    // (scheme::ReportWait). matched_writers(), not matched(): this runs under m_ in another
    // reader's handler, and matched() takes the report reader's lock, which its own handler
    // holds while it waits for m_.
    if (clock_ == Clock::kLockstep && report_r_) {
      const bool missing =
          !report_wait_.lost() && report_newest_ < sensor_->newest_report_through(seq);
      const bool matched = missing && !report_r_->matched_writers().empty();
      const double now_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count();
      switch (report_wait_.check(missing, matched, now_s)) {
        case scheme::ReportWait::Verdict::kWait:
          return false;
        case scheme::ReportWait::Verdict::kLost:
          spdlog::warn(
              "tick {}: no gust report for {} s: the sensor is taken as lost, the decay law "
              "until it reports again",
              k, report_wait_.patience_s());
          break;
        case scheme::ReportWait::Verdict::kSolve:
          break;
      }
    }
    while (!reports_.empty() && reports_.front().seq <= seq) {
      stage_->on_preview(reports_.front());
      reports_.pop_front();
    }
    // Latency compensation (realtime): solve from the state predicted over the delay plans have
    // had, for the tick the plan will apply from.
    model::State x = dds::to_state(st);
    long lead = 0;
    if (compensate_) {
      lead = compensator_.lead_for(k, order_.last_tick());
      if (lead < 0) {
        // The last plan published already applies from the run's last tick: nothing to solve.
        ++skipped_;
        if (st.hdr().flags() & msg::kFlagEndOfRun) plan_w_.end_deadline_count();
        states_.pop_front();
        continue;
      }
      if (lead > 0) x = compensator_.predict(x, k, lead, have_last_plan_ ? &last_plan_ : nullptr);
      if (lead != lead_ticks_) {
        spdlog::info("latency compensation: plans now solved {} ticks ahead", lead);
        lead_ticks_ = lead;
      }
    }
    const nmpc::Plan& p =
        stage_->solve({k + lead, seq, st.hdr().sim_time_s()}, x, bounds_.for_solve(k),
                      estimate_r_ ? estimates_.for_solve(k) : scheme::EstimateSample{});
    if (compensate_) compensator_.published(k, p.tick);
    if (p.usable()) {
      last_plan_ = p;
      have_last_plan_ = true;
    }
    ++solves_;
    if (p.preview_steps == 0) ++preview_fallbacks_;
    solve_ms_last_ = p.solve_ms;
    solve_ms_max_ = std::max(solve_ms_max_, p.solve_ms);
    if (!p.usable()) {
      if (failures_++ % 20 == 0) {
        spdlog::warn("tick {}: solve {} ({} failures so far)", k, nmpc::to_string(p.status),
                     failures_);
      }
    }
    dds::from_plan(p, &plan_msg_);
    plan_msg_.source(static_cast<std::uint16_t>(source_));
    // The state's stamp is the plant's host's clock: on ours it is offset_ later.
    if (clock_ == Clock::kRealtime)
      hold_until_phase(st.hdr().publish_ns() +
                       static_cast<std::uint64_t>(std::llround(offset_.offset_ns())));
    dds::stamp(plan_msg_.hdr(), seq, p.tick, st.hdr().sim_time_s(), 0);
    if (!plan_w_.write(plan_msg_)) spdlog::warn("plan {}: write failed", k);
    if (plan_journal_) plan_journal_->push(plan_msg_);
    const auto& r = rx_[static_cast<size_t>(k) % rx_.size()];
    if (cmd_r_ && r.first == seq && r.second != 0) {
      sent_[sent_next_++ % sent_.size()] = {st.hdr().publish_ns(), r.second,
                                            plan_msg_.hdr().publish_ns()};
    }
    node_.health().last_seq = seq;
    if (st.hdr().flags() & msg::kFlagEndOfRun) plan_w_.end_deadline_count();
    states_.pop_front();
  }
  return true;
}

void NmpcService::log_offset(const char* when) {
  offset_logged_ = offset_.exchanges();
  if (!offset_.known()) {
    spdlog::info("clock offset to the plant's host: not measured (no plan came back)");
    return;
  }
  spdlog::info(
      "clock offset to the plant's host (ours minus its), {}: {:.3f} ms +- {:.3f} ms ({} "
      "exchanges)",
      when, offset_.offset_ns() * 1e-6, offset_.uncertainty_ns() * 1e-6, offset_.exchanges());
}

void NmpcService::hold_until_phase(std::uint64_t state_publish_ns) {
  // Realtime: indi applies plan k from tick k+1 on (it issues command k before the solve ends),
  // so holding the plan until a fixed phase of the period costs the control nothing and makes
  // plans arrive 10 ms apart whatever each solve took: the deadline (1.5 periods) then sees the
  // solve's variation only beyond the phase. Never longer than the phase (clocks of two hosts).
  // Not scaled with nmpc_period_ticks: a 6.67 Hz plan must still arrive within its first tick,
  // or indi would go on with the previous one beyond realtime.plan_max_age_ms.
  const double phase_ns = s_.realtime.plan_publish_phase_ms * 1e6;
  if (phase_ns <= 0.0) return;
  const std::uint64_t now = dds::wall_ns();
  const double wait_ns = std::min(
      phase_ns, static_cast<double>(state_publish_ns) + phase_ns - static_cast<double>(now));
  if (wait_ns > 0.0) std::this_thread::sleep_for(std::chrono::nanoseconds(std::llround(wait_ns)));
}

int NmpcService::run() {
  dds::ConsumerLoop loop;
  loop.take_inputs = [this] {
    take_commands();
    if (inline_) return;
    take_states();
    take_bounds();
    take_estimates();
    take_reports();
  };
  // plan: indi and logger; bound: the monitor's writer, when the bound is online.
  loop.outputs_matched = [this] {
    // The state reader too (best effort in realtime: it drops what comes before it matched).
    return plan_w_.matched() >= 2 && state_r_.matched() >= 1 &&
           (!s_.controller.wbar_online || bound_r_.matched() >= 1) &&
           (!estimate_r_ || estimate_r_->matched() >= 1) &&
           (!report_r_ || report_r_->matched() >= 1);
  };
  loop.step = [this] {
    std::lock_guard<std::mutex> l(m_);
    // Inline, a solve waiting for a sensor that sends nothing more is retried from here.
    if (inline_ && report_wait_.waiting()) step();
    const bool idle = inline_ ? states_.empty() : step();
    return end_ && idle;
  };
  dds::follow_states(loop, state_r_, m_, states_, end_);
  dds::run_consumer(node_, board_, closed_loop_, loop);
  state_r_.stop_handler();
  bound_r_.stop_handler();
  if (report_r_) report_r_->stop_handler();
  dds::wait_for_readers(node_, &board_, dds::kConsumerAckLimit,
                        [this](auto slice) { return plan_w_.wait_acked(slice); });
  if (report_r_) {
    spdlog::info("gust preview: {} reports, {} of {} solves without a fresh one (the decay law)",
                 report_r_->taken(), preview_fallbacks_, solves_);
  }
  if (cmd_r_) log_offset("at the end");
  spdlog::info(
      "done: {} solves, {} failed, {} ticks skipped, solve max {:.2f} ms, {} plan deadline "
      "misses offered",
      solves_, failures_, skipped_, solve_ms_max_, plan_w_.deadline_misses());
  dds::close_journal(plan_journal_);
  node_.set_state(end_ || !closed_loop_ ? ServiceState::kFinished : ServiceState::kFailed);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

}  // namespace gustguard
