#include "rogue_payloads.hpp"

#include <algorithm>
#include <stdexcept>

#include "gustguard/nmpc/plan.hpp"

namespace gustguard::rogue {
namespace {

const std::vector<std::string> kAttacks = {"command", "plan",  "bound",     "status",
                                           "future",  "alpha", "malformed", "impersonate"};

// Where the serializations with a bool off and on differ: that byte set to 2.
Bytes bool_two(const Bytes& off, const Bytes& on) {
  Bytes b = off;
  for (size_t i = 0; i < b.size() && i < on.size(); ++i) {
    if (b[i] != on[i]) {
      b[i] = 2;
      return b;
    }
  }
  return Bytes{};
}

}  // namespace

std::set<std::string> parse_attacks(const std::string& list) {
  std::set<std::string> want;
  for (size_t a = 0, b; a <= list.size(); a = b + 1) {
    b = list.find(',', a);
    if (b == std::string::npos) b = list.size();
    const std::string s = list.substr(a, b - a);
    if (s == "all") {
      want.insert(kAttacks.begin(), kAttacks.end());
    } else if (s == "state" || std::find(kAttacks.begin(), kAttacks.end(), s) != kAttacks.end()) {
      // "state" (the next seqs, a wing at rest) is a flood's, not one of "all".
      want.insert(s);
    } else {
      throw std::invalid_argument(
          "--attack: no attack '" + s +
          "' (all, command, plan, bound, status, future, alpha, malformed, impersonate, state)");
    }
  }
  return want;
}

msg::Plan usable_plan(long long tick) {
  msg::Plan p;
  dds::stamp(p.hdr(), tick * 10, tick, tick * 0.01);
  p.horizon(msg::kMaxHorizon);
  p.step_s(0.01);
  for (auto& u : p.u()) u = kFlapMin;
  for (auto& x : p.x()) x[4] = kFlapMin;
  for (auto& a : p.alpha_hi()) a = 0.35;
  for (auto& a : p.alpha_lo()) a = -0.35;
  p.status(static_cast<uint16_t>(nmpc::SolveStatus::kSuccess));
  return p;
}

Payloads payloads(long long seq, long long tick, double sim_t) {
  msg::Header h;
  dds::stamp(h, seq, seq / 10, sim_t);
  auto with_hdr = [&](auto m) {
    m.hdr(h);
    return m;
  };
  Payloads out;
  auto& valid = out.valid;
  valid[dds::topic::kState] = serialized<msg::StatePubSubType>(with_hdr(msg::State{}));
  valid[dds::topic::kTruth] = serialized<msg::TruthPubSubType>(with_hdr(msg::Truth{}));
  valid[dds::topic::kPlan] = serialized<msg::PlanPubSubType>(usable_plan(tick));
  const msg::Command c = with_hdr(msg::Command{});
  valid[dds::topic::kCommand] = serialized<msg::CommandPubSubType>(c);
  const msg::Residue r = with_hdr(msg::Residue{});
  valid[dds::topic::kResidue] = serialized<msg::ResiduePubSubType>(r);
  valid[dds::topic::kBound] = serialized<msg::BoundPubSubType>(with_hdr(msg::Bound{}));
  msg::PlantStatus ps;
  ps.health().version(msg::kIdlVersion);
  valid[dds::status_topic("plant")] = serialized<msg::PlantStatusPubSubType>(ps);
  valid[dds::status_topic("indi")] = serialized<msg::IndiStatusPubSubType>(msg::IndiStatus{});
  valid[dds::status_topic("nmpc")] = serialized<msg::NmpcStatusPubSubType>(msg::NmpcStatus{});
  valid[dds::status_topic("bound")] = serialized<msg::BoundStatusPubSubType>(msg::BoundStatus{});
  valid[dds::status_topic("logger")] = serialized<msg::LoggerStatusPubSubType>(msg::LoggerStatus{});

  msg::Command c1 = c;
  c1.saturated(true);
  out.bad_bool[dds::topic::kCommand] =
      bool_two(valid[dds::topic::kCommand], serialized<msg::CommandPubSubType>(c1));
  msg::Residue r1 = r;
  r1.valid(true);
  out.bad_bool[dds::topic::kResidue] =
      bool_two(valid[dds::topic::kResidue], serialized<msg::ResiduePubSubType>(r1));
  return out;
}

}  // namespace gustguard::rogue
