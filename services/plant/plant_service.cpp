#include "plant_service.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/run/end_of_run.hpp"

namespace gustguard {

using dds::Clock;
using dds::ServiceState;
using std::chrono::steady_clock;

namespace {
bool has(const std::vector<std::string>& v, const char* s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
}  // namespace

PlantService::PlantService(const dds::ServiceOptions& opt, const Options& po)
    : s_(opt.scenario),
      clock_(opt.clock),
      po_(po),
      closed_loop_(opt.scenario.closed_loop()),
      order_(opt.scenario),
      plant_(opt.scenario),
      node_("plant", opt.domain, opt.clock),
      state_w_(node_.participant(), dds::topic::kState, dds::data_profile(clock_),
               dds::Deadline{clock_ == Clock::kRealtime ? 1.5 * opt.scenario.dt_s : 0.0}),
      truth_w_(node_.participant(), dds::topic::kTruth, dds::data_profile(clock_)),
      cmd_r_(node_.participant(), dds::topic::kCommand, dds::control_profile(clock_),
             dds::Deadline{clock_ == Clock::kRealtime && closed_loop_
                               ? 1.5 * opt.scenario.controller.control_period_s
                               : 0.0}),
      status_w_(dds::make_status_writer<msg::PlantStatus, msg::PlantStatusPubSubType>(node_)),
      hold_(opt.scenario),
      cmd_ticks_(order_.last_tick(), 0) {
  if (po_.expect.size() == 1 && po_.expect[0] == "none")
    po_.expect.clear();
  else if (po_.expect.empty()) {
    po_.expect = {"logger"};
    if (closed_loop_) po_.expect.insert(po_.expect.end(), {"indi", "nmpc", "bound"});
    if (closed_loop_ && opt.workers > 1) po_.expect.push_back("standby");
    if (closed_loop_ && s_.sensors.gust_preview.on) po_.expect.push_back("gustsensor");
  }
  for (const auto& e : po_.expect) {
    if (e == "plant" || std::find(dds::service_names().begin(), dds::service_names().end(), e) ==
                            dds::service_names().end()) {
      throw std::invalid_argument("--expect: no service '" + e + "'");
    }
  }
  board_ = std::make_unique<dds::StatusBoard>(node_.participant(), po_.expect);
  if (!po_.journal_dir.empty()) {
    // 30 s of samples: the journal's thread, at normal priority, may fall that far behind.
    const auto cap = static_cast<std::size_t>(std::ceil(30.0 / s_.dt_s));
    state_journal_ =
        dds::open_journal<msg::State, msg::StatePubSubType>(po_.journal_dir, "plant", "state", cap);
    truth_journal_ =
        dds::open_journal<msg::Truth, msg::TruthPubSubType>(po_.journal_dir, "plant", "truth", cap);
  }
  node_.attach(cmd_r_.condition());
  board_->attach(node_);
  node_.set_status_publisher([this] { publish_status(); });
  if (s_.open_ended && clock_ == dds::Clock::kLockstep) {
    throw std::invalid_argument(s_.file +
                                ": duration_s: until_stopped needs --clock realtime (a lockstep "
                                "run has no wall clock to stop it by)");
  }
  // An until_stopped run: the first SIGINT/SIGTERM ends the run at the next tick (the others end
  // on its last sample as at a planned end, and the record is closed); a second one stops at once.
  dds::set_stop_handler([this] {
    if (s_.open_ended && !end_requested_.exchange(true)) return;
    node_.request_stop();
  });
  spdlog::info("scenario {}: {} scheme, {} samples, {} clock; start barrier waits for [{}]",
               s_.name, s_.controller.scheme, order_.last_seq() + 1, dds::to_string(clock_),
               fmt::join(po_.expect, ", "));
}

void PlantService::publish_status() {
  msg::PlantStatus st;
  auto& h = node_.health();
  h.samples_in = cmd_r_.taken();
  h.samples_out = state_w_.written() + truth_w_.written();
  h.rejected = rejections_.count() + (board_ ? board_->rejected() : 0);
  h.deadline_misses = cmd_r_.deadline_misses();
  h.fallbacks = hold_.held() + hold_.zeroed();
  node_.fill(st.health());
  st.overruns(overruns_);
  st.command_held(hold_.held());
  st.command_zeroed(hold_.zeroed());
  st.run_wall_s(run_wall_s_);
  status_w_.write(st);
}

bool PlantService::start_barrier() {
  // Samples sent before a reader matched are lost: publish nothing until every expected reader
  // of state and truth has matched, indi's command writer has matched us, and every expected
  // service says it is ready (its own writers have matched their readers).
  const int want_state = has(po_.expect, "indi") + has(po_.expect, "nmpc") +
                         has(po_.expect, "logger") + has(po_.expect, "standby") +
                         has(po_.expect, "gustsensor");
  const int want_truth = has(po_.expect, "logger");
  const int want_cmd = closed_loop_ && has(po_.expect, "indi") ? 1 : 0;
  const auto t0 = steady_clock::now();
  auto last_log = t0;
  while (node_.wait(std::chrono::milliseconds(20))) {
    take_commands();
    board_->poll();
    std::vector<std::string> missing;
    for (const auto& e : po_.expect) {
      if (!board_->at_least(e, ServiceState::kReady)) missing.push_back(e);
    }
    const bool ok = missing.empty() && state_w_.matched() >= want_state &&
                    truth_w_.matched() >= want_truth && cmd_r_.matched() >= want_cmd;
    if (ok) {
      spdlog::info(
          "start barrier passed after {:.3f} s (state readers {}, truth readers {}, "
          "command writers {})",
          std::chrono::duration<double>(steady_clock::now() - t0).count(), state_w_.matched(),
          truth_w_.matched(), cmd_r_.matched());
      return true;
    }
    const auto now = steady_clock::now();
    if (now - t0 > std::chrono::duration<double>(po_.start_timeout_s)) {
      spdlog::error(
          "start barrier: gave up after {} s; not ready: [{}]; state readers {}/{}, "
          "truth readers {}/{}, command writers {}/{}",
          po_.start_timeout_s, fmt::join(missing, ", "), state_w_.matched(), want_state,
          truth_w_.matched(), want_truth, cmd_r_.matched(), want_cmd);
      return false;
    }
    if (now - last_log > std::chrono::seconds(2)) {
      last_log = now;
      spdlog::info(
          "start barrier: waiting for [{}]; state readers {}/{}, truth readers {}/{}, "
          "command writers {}/{}",
          fmt::join(missing, ", "), state_w_.matched(), want_state, truth_w_.matched(), want_truth,
          cmd_r_.matched(), want_cmd);
    }
  }
  return false;
}

void PlantService::take_commands() {
  std::uint64_t rx = 0;
  // indi's command k comes from state 10k, which the plant has published: never ahead of it.
  dds::take_admitted_ticks(
      rejections_, cmd_r_, cmd_writers_, envelope_, cmd_ticks_, std::max(tick_now_, 0L), cmd_msg_,
      [&](const msg::Command& c) { hold_.offer(c.hdr().tick(), c.beta_c(), rx); }, &rx);
}

void PlantService::publish_state(long i, std::uint32_t flags) {
  dds::stamp(state_msg_.hdr(), i, order_.tick_of(i), plant_.time(), flags);
  tick_now_ = order_.tick_of(i);
  dds::from_state(plant_.measured(), &state_msg_);
  if (!state_w_.write(state_msg_)) spdlog::warn("state {}: write failed", i);
  if (state_journal_) state_journal_->push(state_msg_);
  node_.health().last_seq = i;
}

void PlantService::publish_truth(long i, const scheme::CommandHold::Applied& a,
                                 std::uint32_t flags) {
  fill_truth(i, a, flags);
  if (!truth_w_.write(truth_msg_)) spdlog::warn("truth {}: write failed", i);
  if (truth_journal_) truth_journal_->push(truth_msg_);
}

void PlantService::fill_truth(long i, const scheme::CommandHold::Applied& a, std::uint32_t flags) {
  dds::stamp(truth_msg_.hdr(), i, order_.tick_of(i), plant_.time(), flags);
  const model::State& x = plant_.truth();
  for (int j = 0; j < model::kNx; ++j) truth_msg_.x()[j] = x[j];
  truth_msg_.gust_mps(plant_.gust_velocity());
  truth_msg_.beta_c(a.beta_c);
  truth_msg_.command_age_ms(a.age_ms);
  truth_msg_.command_source(static_cast<uint16_t>(a.source));
}

int PlantService::run_lockstep() {
  const auto t0 = steady_clock::now();
  const long n = order_.last_seq();
  scheme::CommandHold::Applied applied = hold_.lockstep();
  for (long i = 0; i <= n; ++i) {
    const std::uint32_t flags = i == n ? msg::kFlagEndOfRun : 0;
    publish_state(i, flags);
    if (closed_loop_ && order_.is_tick_sample(i)) {
      // The truth of the last tick goes out now, while the controllers work on state 10k: off the
      // critical path of the tick (only the logger reads it).
      flush_truth();
      const long k = order_.tick_of(i);
      const auto w0 = steady_clock::now();
      for (;;) {
        take_commands();
        // The status samples too: a status reader left with data keeps the waitset triggered,
        // and the plant would spin here on a whole core.
        board_->poll();
        if (order_.plant_may_integrate(k, hold_.newest_tick())) break;
        if (!node_.wait(std::chrono::milliseconds(100))) return 1;
        if (steady_clock::now() - w0 > std::chrono::duration<double>(po_.tick_timeout_s)) {
          spdlog::error("lockstep: no command for tick {} after {} s (indi matched: {})", k,
                        po_.tick_timeout_s, cmd_r_.matched());
          return 1;
        }
      }
      if (hold_.newest_tick() != k) {
        spdlog::warn("lockstep: command of tick {} while waiting for {}", hold_.newest_tick(), k);
      }
      applied = hold_.lockstep();
    }
    fill_truth(i, applied, flags);
    pending_truth_.push_back(truth_msg_);
    if (!closed_loop_ && pending_truth_.size() >= static_cast<size_t>(order_.samples_per_tick())) {
      flush_truth();
    }
    if (i < n) plant_.step(applied.beta_c);
    if (node_.stop_requested()) return 1;
    if (i % 1000 == 0) node_.wait(std::chrono::nanoseconds(0));  // status when due
  }
  flush_truth();
  run_wall_s_ = std::chrono::duration<double>(steady_clock::now() - t0).count();
  return 0;
}

void PlantService::flush_truth() {
  for (auto& m : pending_truth_) {
    m.hdr().publish_ns(dds::wall_ns());
    if (!truth_w_.write(m)) spdlog::warn("truth {}: write failed", m.hdr().seq());
    if (truth_journal_) truth_journal_->push(m);
  }
  pending_truth_.clear();
}

int PlantService::run_realtime() {
  // 1 kHz on the wall clock: each period takes the newest command, publishes the sample and
  // integrates one step with what the stale-command rule (CommandHold) applies.
  long n = order_.last_seq();
  const long period_ns = std::lround(s_.dt_s * 1e9);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto t0 = steady_clock::now();
  const std::uint64_t start_ns = dds::wall_ns();
  for (long i = 0; i <= n; ++i) {
    if (end_requested_.load() && n == order_.last_seq() && i < n) {
      n = order_.end_after(i);
      spdlog::info("stop requested at sample {}: the run ends at sample {} ({:.3f} s)", i, n,
                   static_cast<double>(n) * s_.dt_s);
    }
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    const long late_ns = (now.tv_sec - next.tv_sec) * 1000000000L + (now.tv_nsec - next.tv_nsec);
    if (late_ns > period_ns)
      ++overruns_;
    else if (late_ns < 0)
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }

    const std::uint32_t flags = i == n ? msg::kFlagEndOfRun : 0;
    publish_state(i, flags);
    take_commands();
    const std::uint64_t zeroed_before = hold_.zeroed();
    const scheme::CommandHold::Applied a = hold_.realtime(dds::wall_ns(), start_ns);
    if (hold_.zeroed() != zeroed_before && zeroed_before % 1000 == 0) {
      spdlog::warn("command {:.1f} ms old (hold {} ms): flap commanded to zero ({} samples so far)",
                   a.age_ms, s_.realtime.command_hold_ms, hold_.zeroed());
    }
    publish_truth(i, a, flags);
    if (i < n) plant_.step(a.beta_c);
    if (node_.stop_requested()) return 1;
    if (i % 100 == 0) node_.wait(std::chrono::nanoseconds(0));  // status when due
  }
  cmd_r_.end_deadline_count();
  run_wall_s_ = std::chrono::duration<double>(steady_clock::now() - t0).count();
  spdlog::info(
      "realtime: {} overruns, {} samples with a held command, {} zeroed, {} command "
      "deadline misses",
      overruns_, hold_.held(), hold_.zeroed(), cmd_r_.deadline_misses());
  return 0;
}

void PlantService::close_journals() {
  // Before the plant says it finished: the logger merges the files once it has.
  dds::close_journal(state_journal_);
  dds::close_journal(truth_journal_);
}

void PlantService::finish() {
  // Every reader must have the last samples before the participant goes (end_of_run.hpp).
  dds::wait_for_readers(node_, board_.get(), dds::kPlantAckLimit, [this](auto slice) {
    return state_w_.wait_acked(slice) && truth_w_.wait_acked(slice);
  });
}

int PlantService::run() {
  node_.publish_status();
  if (!start_barrier()) {
    node_.set_state(ServiceState::kFailed);
    status_w_.wait_acked(std::chrono::milliseconds(500));
    return node_.stop_requested() ? 3 : 1;
  }
  node_.set_state(ServiceState::kRunning);
  const int rc = clock_ == Clock::kLockstep ? run_lockstep() : run_realtime();
  close_journals();
  if (rc == 0) {
    finish();
    spdlog::info("run done: {} samples in {:.3f} s wall", node_.health().last_seq + 1, run_wall_s_);
    node_.set_state(ServiceState::kFinished);
  } else {
    node_.set_state(ServiceState::kFailed);
  }
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  if (rc != 0 && node_.stop_requested()) {
    spdlog::warn("stopped by a signal before the end of the run");
    return 3;
  }
  return rc;
}

}  // namespace gustguard
