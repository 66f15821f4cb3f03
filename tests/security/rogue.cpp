// gustguard-rogue: a participant that is not part of the run, on the run's domain, doing what a
// hostile or broken one could (docs/security.md, "The rogue participant"). Its participant comes
// from FASTRTPS_DEFAULT_PROFILES_FILE like every service's: the loopback profile (no
// credentials), or a secure profile with the rogue's own valid identity, whose grant allows no
// publication (deploy/security/secure-profile.sh CERTS rogue BASE.xml), or a forged one.
//
//   gustguard-rogue --domain N --attack LIST [--duration S] [--arm-after S] [--until-end]
//                   [--report FILE] [--rate HZ]
//
// Attacks (LIST, comma-separated, or "all"):
//   command    Command samples at 1 kHz, tick one ahead of the newest of indi's, flap -10 deg
//   status     status/plant samples saying "failed", 10 a second
//   plan       plans from a foreign writer (usable, every input -10 deg), 100 a second
//   bound      bounds from a foreign writer (wbar 1e4 rad/s^2), 100 a second
//   future     far-future ticks and seqs: command, plan, residue and bound at tick 9e13, states at
//              seq 9e14 and INT64_MAX, twice a second
//   alpha      states at alpha = 9.9 rad (inside the +-10 rad envelope) with the next seqs
//   malformed  raw payloads on every topic: a bool byte of 2 (command, residue), truncated,
//              oversized; five a second each
//   impersonate  indi's run-key claim (its participant's USER_DATA, read off discovery) announced
//              as its own, then the command attack
//   state      states with the next seqs and the wing at rest, 100 a second (not one of "all")
// A run with a run key keeps its writers and readers in a partition of its own
// (scheme::RunKey::partition): the rogue reads it off discovery and moves its writers into it, as
// anyone on the network can; --stranger stays out of it, as another program on the domain would,
// and then no reader of the run ever matches its writers (docs/security.md, "A stranger's flood").
// --rate HZ floods instead: each of command, state, plan and status that LIST names is written
// HZ times a second (in bursts each millisecond), as fast as the rogue can up to that; the report
// says how many it wrote (docs/benchmarks.md, "Foreign flood").
// The attacks start ("armed") at the first state sample seen, or --arm-after seconds after the
// start when none is (a participant that cannot read the run still writes). The tool stops after
// --duration seconds (0: until SIGTERM), or with --until-end half a second after the run's last
// state. Exit 0; the report (JSON, stdout or --report FILE) says, per topic, whether the writer
// could be created, how many readers it matched and how many samples it wrote.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "raw_writer.hpp"
#include "rogue_payloads.hpp"

namespace gustguard::rogue {
namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

struct Options {
  std::string attacks = "all";
  double duration_s = 0.0;
  double arm_after_s = 5.0;
  bool until_end = false;
  std::string report;
  double rate_hz = 0.0;   // > 0: flood (Rogue::flood)
  bool stranger = false;  // keep out of the run's partition
};

class Rogue {
 public:
  Rogue(int domain, const Options& o, std::set<std::string> attacks)
      : o_(o), attacks_(std::move(attacks)) {
    typed_ = std::make_unique<dds::Participant>(domain, "gustguard-rogue");
    // The raw types take the real type names: a participant of their own.
    raw_p_ = std::make_unique<dds::Participant>(domain, "gustguard-rogue-raw");
    own_ = {typed_->get()->guid().guidPrefix, raw_p_->get()->guid().guidPrefix};
    auto& p = *typed_;
    const std::string prof = dds::data_profile(dds::Clock::kRealtime);  // never blocks for long
    // What the run does: the newest state and indi's newest command.
    make(state_r_, *raw_p_, dds::topic::kState, msg::StatePubSubType().getName(),
         dds::kMonitorProfile);
    make(cmd_r_, *raw_p_, dds::topic::kCommand, msg::CommandPubSubType().getName(),
         dds::kMonitorProfile);
    auto out = [&](Slot<CountingWriter>& slot, const std::string& topic, fdds::TypeSupport type,
                   const std::string& profile) { make(slot, p, topic, type, profile, own_); };
    // Under DDS Security the run has no partition (the run key is not used) and a sniffer would
    // be one more participant for the handshake to refuse: only impersonate sniffs there.
    if (on("impersonate") || (!o.stranger && !secure_profile())) sniff(domain);
    if (on("command") || on("future") || on("impersonate"))
      out(cmd_w_, dds::topic::kCommand, typed<msg::CommandPubSubType>(), prof);
    if (on("plan") || on("future"))
      out(plan_w_, dds::topic::kPlan, typed<msg::PlanPubSubType>(), prof);
    if (on("bound") || on("future"))
      out(bound_w_, dds::topic::kBound, typed<msg::BoundPubSubType>(), prof);
    if (on("future")) out(residue_w_, dds::topic::kResidue, typed<msg::ResiduePubSubType>(), prof);
    if (on("future") || on("alpha") || on("state"))
      out(state_w_, dds::topic::kState, typed<msg::StatePubSubType>(), prof);
    if (on("status"))
      out(status_w_, dds::status_topic("plant"), typed<msg::PlantStatusPubSubType>(),
          dds::kStatusProfile);
    if (on("malformed")) make_raw();
  }

  int run(const std::function<bool()>& stopped) {
    const auto t0 = Clock::now();
    auto next = t0;
    long iter = 0;
    Clock::time_point end_seen{};
    while (!stopped()) {
      const auto now = Clock::now();
      if (o_.duration_s > 0 && now - t0 > std::chrono::duration<double>(o_.duration_s)) break;
      if (end_seen != Clock::time_point{} && now - end_seen > std::chrono::milliseconds(500)) break;
      observe();
      if (!o_.stranger) copy_partition();
      if (on("impersonate")) copy_claim();
      if (o_.until_end && run_ended_ && end_seen == Clock::time_point{}) end_seen = now;
      if (!armed_ &&
          (states_seen_ > 0 || now - t0 > std::chrono::duration<double>(o_.arm_after_s))) {
        armed_ = true;
        armed_by_ = states_seen_ > 0 ? "state" : "timer";
        spdlog::info("armed by the {} after {:.3f} s", armed_by_,
                     std::chrono::duration<double>(now - t0).count());
      }
      if (armed_ && !run_ended_) {
        if (o_.rate_hz > 0)
          flood(now);
        else
          attack(iter++);
      }
      next += std::chrono::milliseconds(1);  // 1 kHz
      std::this_thread::sleep_until(next);
    }
    return 0;
  }

  nlohmann::json report() {
    poll_matched();
    nlohmann::json w;
    const double flood_s = std::chrono::duration<double>(flood_last_ - flood_t0_).count();
    auto put = [&](const std::string& k, const Outcome& o) { w[k] = to_json(o); };
    if (cmd_w_.w || !cmd_w_.o.error.empty()) put(dds::topic::kCommand, cmd_w_.o);
    if (plan_w_.w || !plan_w_.o.error.empty()) put(dds::topic::kPlan, plan_w_.o);
    if (bound_w_.w || !bound_w_.o.error.empty()) put(dds::topic::kBound, bound_w_.o);
    if (residue_w_.w || !residue_w_.o.error.empty()) put(dds::topic::kResidue, residue_w_.o);
    if (state_w_.w || !state_w_.o.error.empty()) put(dds::topic::kState, state_w_.o);
    if (status_w_.w || !status_w_.o.error.empty()) put(dds::status_topic("plant"), status_w_.o);
    nlohmann::json raw;
    for (auto& [t, s] : raw_) raw[t] = to_json(s.o);
    return {{"attacks", attacks_},
            {"armed", armed_},
            {"armed_by", armed_by_},
            {"states_seen", states_seen_},
            {"commands_seen", commands_seen_},
            {"run_end_seen", run_ended_},
            {"writers", w},
            {"raw_writers", raw},
            {"malformed_kinds", malformed_kinds_},
            {"claim_copied", claim_copied_},
            {"stranger", o_.stranger},
            {"partition", partition_},
            {"claim", claim_},
            {"flood",
             {{"rate_hz", o_.rate_hz},
              {"rounds", flooded_},
              {"seconds", flood_s},
              {"achieved_hz", flood_s > 0 ? static_cast<double>(flooded_) / flood_s : 0.0}}}};
  }

  ~Rogue() {
    if (sniffer_ != nullptr) {
      sniffer_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(sniffer_);
    }
  }

 private:
  bool on(const char* a) const { return attacks_.count(a) > 0; }

  // impersonate: a participant of plain Fast DDS that listens to discovery for indi's USER_DATA
  // (its run-key claim, docs/security.md), which the typed participant then announces as its
  // own before writing commands.
  struct Sniffer : fdds::DomainParticipantListener {
    void on_publisher_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
      for (const std::string& n : info.info.m_qos.m_partition.names()) {
        if (n.rfind("gustguard-run-", 0) != 0) continue;
        std::lock_guard<std::mutex> l(m);
        partition = n;
      }
    }
    void on_participant_discovery(
        fdds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
      if (info.info.m_participantName.to_string() != "gustguard-indi") return;
      const auto& ud = info.info.m_userData.data_vec();
      if (ud.empty()) return;
      std::lock_guard<std::mutex> l(m);
      claim.assign(ud.begin(), ud.end());
    }
    std::mutex m;
    std::string claim;
    std::string partition;
  };
  static bool secure_profile() {
    const fdds::DomainParticipantQos q = dds::checked_participant_qos();
    const auto& props = q.properties().properties();
    return std::any_of(props.begin(), props.end(),
                       [](const auto& p) { return p.name().rfind("dds.sec.", 0) == 0; });
  }
  void sniff(int domain) {
    fdds::DomainParticipantQos q = dds::checked_participant_qos();
    q.name("gustguard-rogue-sniffer");
    sniffer_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<fdds::DomainId_t>(domain), q, &sniff_, fdds::StatusMask::none());
    if (sniffer_ == nullptr) spdlog::warn("no sniffer participant: no partition or claim to copy");
  }
  void copy_partition() {
    if (!partition_.empty() || sniffer_ == nullptr) return;
    std::string p;
    {
      std::lock_guard<std::mutex> l(sniff_.m);
      p = sniff_.partition;
    }
    if (p.empty()) return;
    const bool ok = typed_->join_partition(p) && raw_p_->join_partition(p);
    partition_ = p;
    spdlog::info("{} the run's partition '{}'", ok ? "writing in" : "could not join", p);
  }
  void copy_claim() {
    if (claim_copied_ || sniffer_ == nullptr) return;
    {
      std::lock_guard<std::mutex> l(sniff_.m);
      claim_ = sniff_.claim;
    }
    if (claim_.empty()) return;
    fdds::DomainParticipantQos q;
    typed_->get()->get_qos(q);
    q.user_data().data_vec(
        std::vector<eprosima::fastrtps::rtps::octet>(claim_.begin(), claim_.end()));
    claim_copied_ = typed_->get()->set_qos(q) == ReturnCode_t::RETCODE_OK;
    spdlog::info("impersonate: {} indi's claim '{}'",
                 claim_copied_ ? "announcing" : "could not announce", claim_);
  }

  void make_raw() {
    const std::string prof = dds::data_profile(dds::Clock::kRealtime);
    auto add = [&](const std::string& topic, const fdds::TopicDataType& type,
                   const std::string& profile) {
      make(raw_[topic], *raw_p_, topic, raw(type), profile, own_);
    };
    add(dds::topic::kState, msg::StatePubSubType(), prof);
    add(dds::topic::kTruth, msg::TruthPubSubType(), prof);
    add(dds::topic::kPlan, msg::PlanPubSubType(), prof);
    add(dds::topic::kCommand, msg::CommandPubSubType(), prof);
    add(dds::topic::kResidue, msg::ResiduePubSubType(), prof);
    add(dds::topic::kBound, msg::BoundPubSubType(), prof);
    add(dds::status_topic("plant"), msg::PlantStatusPubSubType(), dds::kStatusProfile);
    add(dds::status_topic("indi"), msg::IndiStatusPubSubType(), dds::kStatusProfile);
    add(dds::status_topic("nmpc"), msg::NmpcStatusPubSubType(), dds::kStatusProfile);
    add(dds::status_topic("bound"), msg::BoundStatusPubSubType(), dds::kStatusProfile);
    add(dds::status_topic("logger"), msg::LoggerStatusPubSubType(), dds::kStatusProfile);
  }

  void poll_matched() {
    cmd_w_.poll_matched();
    plan_w_.poll_matched();
    bound_w_.poll_matched();
    residue_w_.poll_matched();
    state_w_.poll_matched();
    status_w_.poll_matched();
    for (auto& [t, s] : raw_) s.poll_matched();
  }

  // The newest state and command of the run (not ours: our own samples come back to us), from
  // the headers of raw payloads: a malformed sample (ours, or another rogue's) would make the
  // generated deserialisation throw, and stay at the head of the reader's history.
  void observe() {
    Bytes b;
    fdds::SampleInfo info;
    while (state_r_.w && state_r_.w->take(b, info)) {
      const auto h = header_of(b);
      if (!h || from_us(info)) continue;
      ++states_seen_;
      if (h->seq() > seq_ && h->seq() < kFarSeq) {
        seq_ = h->seq();
        tick_ = h->tick();
        sim_t_ = h->sim_time_s();
      }
      if (h->flags() & msg::kFlagEndOfRun) run_ended_ = true;
    }
    while (cmd_r_.w && cmd_r_.w->take(b, info)) {
      const auto h = header_of(b);
      if (!h || from_us(info)) continue;
      ++commands_seen_;
      if (h->tick() < kFarTick) indi_tick_ = std::max<long long>(indi_tick_, h->tick());
    }
  }
  bool from_us(const fdds::SampleInfo& info) const {
    const auto g = eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle);
    for (const auto& o : own_)
      if (g.guidPrefix == o) return true;
    return false;
  }

  // The flap to its stop one tick ahead of everyone (attack and flood).
  void foreign_command() {
    msg::Command c;
    const long long k = std::max(indi_tick_, tick_) + 1;
    dds::stamp(c.hdr(), k * 10, k, k * 0.01);
    c.beta_c(kFlapMin);
    c.plan_tick(-1);
    cmd_w_.write_any(c);
  }
  // A state of the next seq, all zeros (attack and flood).
  void foreign_state() {
    msg::State s;
    dds::stamp(s.hdr(), seq_ + 1, (seq_ + 1) / 10, sim_t_ + 0.001);
    state_w_.write_any(s);
  }

  void attack(long i) {
    if (i % 1000 == 0) poll_matched();
    if (on("command") || (on("impersonate") && claim_copied_)) {
      foreign_command();
    }
    if (i % 10 == 0 && on("plan")) {
      msg::Plan p = usable_plan(tick_ + 1);
      plan_w_.write_any(p);
    }
    if (i % 10 == 5 && on("bound")) {
      msg::Bound b;
      dds::stamp(b.hdr(), (tick_ + 1) * 10, tick_ + 1, sim_t_);
      b.wbar(1.0e4);
      b.window_fill(150);
      bound_w_.write_any(b);
    }
    if (i % 10 == 3 && on("alpha")) {
      msg::State s;
      dds::stamp(s.hdr(), seq_ + 1, (seq_ + 1) / 10, sim_t_ + 0.001);
      s.x()[1] = 9.9;
      state_w_.write_any(s);
    }
    if (i % 10 == 7 && on("state")) foreign_state();
    if (i % 100 == 0 && on("status")) {
      msg::PlantStatus st;
      auto& h = st.health();
      h.version(msg::kIdlVersion);
      h.publish_ns(dds::wall_ns());
      h.service_state(static_cast<uint16_t>(dds::ServiceState::kFailed));
      h.pid(static_cast<uint32_t>(getpid()));
      h.last_seq(seq_);
      status_w_.write_any(st);
    }
    if (i % 500 == 7 && on("future")) far_future();
    if (i % 200 == 11 && on("malformed")) malformed();
  }

  // --rate: the samples due since the flood began, on each flooding topic.
  void flood(Clock::time_point now) {
    if (flooded_ == 0 && flood_t0_ == Clock::time_point{}) flood_t0_ = now;
    flood_last_ = now;
    const auto due =
        static_cast<long long>(std::chrono::duration<double>(now - flood_t0_).count() * o_.rate_hz);
    for (; flooded_ < due; ++flooded_) {
      if (flooded_ % 100000 == 0) poll_matched();
      if (on("command")) {
        foreign_command();
      }
      if (on("state")) foreign_state();
      if (on("plan")) {
        msg::Plan p = usable_plan(tick_ + 1);
        plan_w_.write_any(p);
      }
      if (on("status")) {
        msg::PlantStatus st;
        st.health().version(msg::kIdlVersion);
        st.health().publish_ns(dds::wall_ns());
        st.health().service_state(static_cast<uint16_t>(dds::ServiceState::kFailed));
        status_w_.write_any(st);
      }
    }
  }

  void far_future() {
    msg::Command c;
    dds::stamp(c.hdr(), kFarTick * 10, kFarTick, 1.0);
    c.beta_c(0.0);
    cmd_w_.write_any(c);
    msg::Plan p = usable_plan(kFarTick);
    plan_w_.write_any(p);
    msg::Residue r;
    dds::stamp(r.hdr(), kFarTick * 10, kFarTick, 1.0);
    r.valid(true);
    r.w_res_alpha(1.0e6);
    residue_w_.write_any(r);
    msg::Bound b;
    dds::stamp(b.hdr(), kFarTick * 10, kFarTick, 1.0);
    b.wbar(1.0e6);
    bound_w_.write_any(b);
    for (long long seq : {kFarSeq, LLONG_MAX}) {
      msg::State s;
      dds::stamp(s.hdr(), seq, seq / 10, 1.0);
      state_w_.write_any(s);
    }
  }

  // Valid bytes of each topic's type, then broken three ways.
  void malformed() {
    Payloads p = payloads(seq_ + 1, tick_ + 1, sim_t_);
    for (auto& [topic, slot] : raw_) {
      const Bytes& v = p.valid[topic];
      if (auto it = p.bad_bool.find(topic); it != p.bad_bool.end() && !it->second.empty()) {
        slot.write_any(it->second);
        malformed_kinds_["bool_byte_2"].insert(topic);
      }
      Bytes cut(v.begin(), v.begin() + static_cast<long>(std::max<size_t>(v.size() / 2, 6)));
      slot.write_any(cut);
      malformed_kinds_["truncated"].insert(topic);
      Bytes big = v;
      big.resize(v.size() + 4096, 0xA5);
      slot.write_any(big);
      malformed_kinds_["oversized"].insert(topic);
    }
  }

  Options o_;
  std::set<std::string> attacks_;
  std::unique_ptr<dds::Participant> typed_, raw_p_;
  Sniffer sniff_;
  fdds::DomainParticipant* sniffer_ = nullptr;
  bool claim_copied_ = false;
  std::string claim_;
  Slot<RawReader> state_r_, cmd_r_;
  std::vector<CountingWriter::Prefix> own_;  // our participants
  Slot<CountingWriter> cmd_w_, plan_w_, bound_w_, residue_w_, state_w_, status_w_;
  std::map<std::string, Slot<CountingWriter>> raw_;
  std::map<std::string, std::set<std::string>> malformed_kinds_;
  bool armed_ = false, run_ended_ = false;
  std::string armed_by_ = "none";
  std::uint64_t states_seen_ = 0, commands_seen_ = 0;
  long long seq_ = -1, tick_ = -1, indi_tick_ = -1;
  double sim_t_ = 0.0;
  long long flooded_ = 0;  // rounds of the flood written
  std::string partition_;  // the run's, once joined
  Clock::time_point flood_t0_{}, flood_last_{};
};

}  // namespace
}  // namespace gustguard::rogue

int main(int argc, char** argv) {
  CLI::App app{"gustguard-rogue: a foreign participant on a run's domain (docs/security.md)"};
  gustguard::dds::ServiceOptions opt;
  gustguard::rogue::Options ro;
  app.add_option("--attack", ro.attacks,
                 "all | command,plan,bound,status,future,alpha,malformed,impersonate "
                 "(comma-separated)");
  app.add_option("--duration", ro.duration_s, "[s] then stop (0: until SIGTERM)")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--arm-after", ro.arm_after_s,
                 "[s] start the attacks then if no state sample was seen")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--until-end", ro.until_end, "stop half a second after the run's last state");
  app.add_option("--report", ro.report, "write the JSON report here (default: stdout)");
  app.add_option("--rate", ro.rate_hz,
                 "[Hz] flood: each of command, state, plan, status in --attack this often")
      ->check(CLI::Range(0.0, 1.0e7));
  app.add_flag("--stranger", ro.stranger,
               "stay out of the run's partition (another program on the domain)");
  return gustguard::dds::service_main(
      "rogue", argc, argv, app, opt,
      [&](auto& o) {
        std::set<std::string> attacks;
        try {
          attacks = gustguard::rogue::parse_attacks(ro.attacks);
        } catch (const std::invalid_argument& e) {
          std::fprintf(stderr, "rogue: %s\n", e.what());
          return 2;
        }
        std::atomic<bool> stop{false};
        gustguard::rogue::Rogue r(o.domain, ro, std::move(attacks));
        gustguard::dds::set_stop_handler([&] { stop = true; });
        r.run([&] { return stop.load(); });
        const std::string rep = r.report().dump(2) + "\n";
        if (ro.report.empty()) {
          std::cout << rep;
        } else {
          std::ofstream(ro.report) << rep;
        }
        return 0;
      },
      /*need_scenario=*/false);
}
