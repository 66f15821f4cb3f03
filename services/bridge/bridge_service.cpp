#include "bridge_service.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "topic_json.hpp"

namespace gustguard::view {

struct Bridge::Tap {
  virtual ~Tap() = default;
  // Takes every pending sample and hands each to `out` as (channel, log time [ns], JSON).
  virtual void drain(Bridge& b) = 0;
  virtual dds::fdds::Condition& condition() = 0;
  std::uint32_t channel = 0;
  std::uint64_t taken = 0, foreign = 0, forwarded = 0;
};

namespace {

template <class Msg, class PubSub>
struct TypedTap final : Bridge::Tap {
  TypedTap(dds::Participant& p, const char* topic, std::uint32_t ch)
      : reader(p, topic, dds::kMonitorProfile) {
    channel = ch;
  }
  void drain(Bridge& b) override;
  dds::fdds::Condition& condition() override { return reader.condition(); }
  dds::Reader<Msg, PubSub> reader;
  Msg m;
};

std::uint32_t channel_of(const std::string& topic) {
  const auto& t = topics();
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].topic == topic) return static_cast<std::uint32_t>(i + 1);
  throw std::logic_error("no channel for " + topic);
}

}  // namespace

std::string web_root(const std::string& given) {
  if (!given.empty()) return given;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return (exe.parent_path().parent_path() / "share" / "gustguard" / "web").string();
}

// The pieces of Bridge a tap needs, without making them public.
struct BridgeAccess {
  static bool keyed(Bridge& b) { return b.node_.participant().keyed(); }
  static bool proven(Bridge& b, const dds::WriterId& w) {
    return b.node_.participant().proven_role(w).has_value();
  }
  static FoxgloveServer& server(Bridge& b) { return *b.server_; }
  static bool pass(Bridge& b, std::uint32_t ch, bool last) { return b.pass_rate(ch, last); }
};

template <class Msg, class PubSub>
void TypedTap<Msg, PubSub>::drain(Bridge& b) {
  dds::WriterId from{};
  const bool keyed = BridgeAccess::keyed(b);
  auto& server = BridgeAccess::server(b);
  while (reader.take(m, nullptr, &from)) {
    ++taken;
    // A stranger on the domain (no proof of a role of this run) is counted, not shown.
    if (keyed && !BridgeAccess::proven(b, from)) {
      ++foreign;
      continue;
    }
    if (!server.subscribed(channel)) continue;
    const bool last = (m.hdr().flags() & msg::kFlagEndOfRun) != 0;
    if (!BridgeAccess::pass(b, channel, last)) continue;
    server.publish(channel, m.hdr().publish_ns(), std::make_shared<const std::string>(to_json(m)),
                   last);
    ++forwarded;
  }
}

Bridge::Bridge(const dds::ServiceOptions& opt, const Options& bo)
    : opt_(opt),
      bo_(bo),
      node_("bridge", opt.domain, opt.clock),
      board_(node_.participant(), dds::service_names()) {
  const auto& t = topics();
  std::vector<FoxgloveServer::Channel> channels;
  for (std::size_t i = 0; i < t.size(); ++i)
    channels.push_back(
        {static_cast<std::uint32_t>(i + 1), t[i].topic, t[i].schema_name, json_schema(t[i])});
  min_interval_s_.assign(t.size() + 1, 0.0);
  last_sent_.assign(t.size() + 1, {});
  // "R" entries first, so that a "TOPIC=R" overrides them whatever the order given.
  std::vector<std::string> rates = bo_.max_rate_hz;
  std::stable_partition(rates.begin(), rates.end(),
                        [](const std::string& r) { return r.find('=') == std::string::npos; });
  for (const auto& r : rates) {
    const auto eq = r.find('=');
    const std::string topic = eq == std::string::npos ? "" : r.substr(0, eq);
    const std::string hz = eq == std::string::npos ? r : r.substr(eq + 1);
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(hz, &used);
      if (used != hz.size()) v = -1;
    } catch (const std::exception&) {
      v = -1;
    }
    if (!(v > 0))
      throw std::invalid_argument("--max-rate-hz " + r + ": expected R or TOPIC=R, R > 0 [Hz]");
    if (topic.empty()) {
      for (auto& x : min_interval_s_) x = 1.0 / v;
    } else {
      if (find_topic(topic) == nullptr)
        throw std::invalid_argument("--max-rate-hz " + r + ": no topic '" + topic + "'");
      min_interval_s_[channel_of(topic)] = 1.0 / v;
    }
  }
  FoxgloveServer::Options so;
  so.address = bo_.address;
  so.port = bo_.port;
  so.queue = bo_.queue;
  so.web_root = web_root(bo_.web_root);
  server_ = std::make_unique<FoxgloveServer>(so, std::move(channels));

  auto& p = node_.participant();
  using namespace dds::topic;
  taps_.push_back(
      std::make_unique<TypedTap<msg::State, msg::StatePubSubType>>(p, kState, channel_of(kState)));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Truth, msg::TruthPubSubType>>(p, kTruth, channel_of(kTruth)));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Plan, msg::PlanPubSubType>>(p, kPlan, channel_of(kPlan)));
  taps_.push_back(std::make_unique<TypedTap<msg::Command, msg::CommandPubSubType>>(
      p, kCommand, channel_of(kCommand)));
  taps_.push_back(std::make_unique<TypedTap<msg::Residue, msg::ResiduePubSubType>>(
      p, kResidue, channel_of(kResidue)));
  taps_.push_back(
      std::make_unique<TypedTap<msg::Bound, msg::BoundPubSubType>>(p, kBound, channel_of(kBound)));
  taps_.push_back(std::make_unique<TypedTap<msg::Estimate, msg::EstimatePubSubType>>(
      p, kEstimate, channel_of(kEstimate)));
  taps_.push_back(std::make_unique<TypedTap<msg::GustReport, msg::GustReportPubSubType>>(
      p, kGustReport, channel_of(kGustReport)));
  for (const auto& svc : dds::service_names())
    status_channel_[svc] = channel_of(dds::status_topic(svc));
  for (auto& tap : taps_) node_.attach(tap->condition());
  board_.attach(node_);
  dds::set_stop_handler([this] { node_.request_stop(); });
  const std::string url = bo_.address + ":" + std::to_string(server_->port());
  // On stdout, for whoever started it (launch.sh's log, a test): where to connect.
  std::printf("gustguard-bridge: domain %d on ws://%s (foxglove.websocket.v1), page http://%s/\n",
              opt.domain, url.c_str(), url.c_str());
  std::fflush(stdout);
  spdlog::info("bridge: domain {}, {} channels, page from {}", opt.domain, t.size(), so.web_root);
}

Bridge::~Bridge() {
  // The server's thread goes before the readers it is fed from.
  server_.reset();
}

bool Bridge::pass_rate(std::uint32_t channel, bool last) {
  const double min = min_interval_s_[channel];
  if (min <= 0.0) return true;
  const auto now = std::chrono::steady_clock::now();
  if (!last && std::chrono::duration<double>(now - last_sent_[channel]).count() < min) {
    ++decimated_;
    return false;
  }
  last_sent_[channel] = now;
  return true;
}

int Bridge::run() {
  auto last_stats = std::chrono::steady_clock::now();
  while (node_.wait(std::chrono::milliseconds(100))) {
    for (auto& t : taps_) t->drain(*this);
    board_.poll([&](const std::string& svc, const msg::ServiceHealth& h,
                    const std::function<void(const dds::StatusBoard::FieldSink&)>& visit) {
      const auto it = status_channel_.find(svc);
      if (it == status_channel_.end() || !server_->subscribed(it->second)) return;
      std::vector<dds::fields::Value> values;
      visit(
          [&](const std::string&, const dds::StatusBoard::FieldValue& v) { values.push_back(v); });
      server_->publish(
          it->second, h.publish_ns(),
          std::make_shared<const std::string>(encode(topics()[it->second - 1].columns, values)));
    });
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_stats).count() >= bo_.stats_interval_s) {
      last_stats = now;
      const auto s = server_->stats();
      std::uint64_t taken = 0, foreign = 0;
      for (const auto& t : taps_) {
        taken += t->taken;
        foreign += t->foreign;
      }
      spdlog::info(
          "bridge: {} clients, {} samples taken, {} foreign, {} decimated, {} sent, {} dropped "
          "(slow clients)",
          s.clients, taken, foreign, decimated_, s.sent, s.dropped);
    }
  }
  const auto s = server_->stats();
  spdlog::info("bridge: stopped; {} messages sent, {} dropped for slow clients, {} decimated",
               s.sent, s.dropped, decimated_);
  return 0;
}

}  // namespace gustguard::view
