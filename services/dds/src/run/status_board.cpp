#include "gustguard/dds/run/status_board.hpp"

#include <spdlog/spdlog.h>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/fields.hpp"
#include "gustguard/dds/run/signals.hpp"

namespace gustguard::dds {

struct StatusBoard::Entry {
  virtual ~Entry() = default;
  virtual fdds::Condition& condition() = 0;
  // Takes one sample: its health into *h, and a visitor of all its fields.
  virtual bool take(msg::ServiceHealth* h, std::function<void(const FieldSink&)>* visit) = 0;
  virtual int matched() const = 0;
  std::string service;
  std::uint64_t foreign = 0;  // samples from a writer that is not the service's
};

namespace {
template <class Msg, class PubSub>
struct TypedEntry final : StatusBoard::Entry {
  TypedEntry(Participant& p, const std::string& svc, const std::string& profile)
      : reader(p, status_topic(svc), profile), gate(1, 1.5, {svc}) {
    service = svc;
  }
  fdds::Condition& condition() override { return reader.condition(); }
  bool take(msg::ServiceHealth* h,
            std::function<void(const StatusBoard::FieldSink&)>* visit) override {
    // Only the service's own status writer (a forged "failed" must not stop anyone); a restarted
    // service's takes the place of the one that has been silent for 1.5 status periods.
    WriterId from{};
    bool ok = false;
    while (!ok && reader.take(last, nullptr, &from)) {
      ok = admitted(gate, reader, from);
      if (!ok && (++foreign <= 10 || foreign % 1000 == 0)) {
        spdlog::warn("dropped a status/{} from a writer that is not {} ({} so far)", service,
                     service, foreign);
      }
    }
    if (!ok) return false;
    *h = last.health();
    *visit = [this](const StatusBoard::FieldSink& sink) {
      fields::visit(last,
                    [&](const std::string& n, auto v) { sink(n, StatusBoard::FieldValue(v)); });
    };
    return true;
  }
  int matched() const override { return reader.matched(); }
  Reader<Msg, PubSub> reader;
  scheme::WriterGate gate;
  Msg last;
};

std::unique_ptr<StatusBoard::Entry> make_entry(Participant& p, const std::string& s,
                                               const std::string& profile) {
  if (s == "plant")
    return std::make_unique<TypedEntry<msg::PlantStatus, msg::PlantStatusPubSubType>>(p, s,
                                                                                      profile);
  if (s == "indi")
    return std::make_unique<TypedEntry<msg::IndiStatus, msg::IndiStatusPubSubType>>(p, s, profile);
  if (s == "nmpc" || s == "standby")
    return std::make_unique<TypedEntry<msg::NmpcStatus, msg::NmpcStatusPubSubType>>(p, s, profile);
  if (s == "bound")
    return std::make_unique<TypedEntry<msg::BoundStatus, msg::BoundStatusPubSubType>>(p, s,
                                                                                      profile);
  if (s == "gustsensor")
    return std::make_unique<TypedEntry<msg::GustSensorStatus, msg::GustSensorStatusPubSubType>>(
        p, s, profile);
  if (s == "logger")
    return std::make_unique<TypedEntry<msg::LoggerStatus, msg::LoggerStatusPubSubType>>(p, s,
                                                                                        profile);
  throw std::invalid_argument("no service '" + s + "'");
}

int rank(ServiceState s) {
  switch (s) {
    case ServiceState::kStarting:
      return 0;
    case ServiceState::kReady:
      return 1;
    case ServiceState::kRunning:
      return 2;
    case ServiceState::kFinished:
      return 3;
    case ServiceState::kFailed:
      return -1;
  }
  return -1;
}
}  // namespace

StatusBoard::StatusBoard(Participant& p, const std::vector<std::string>& services,
                         const std::string& profile) {
  for (const auto& s : services) entries_.push_back(make_entry(p, s, profile));
}

StatusBoard::~StatusBoard() = default;

std::uint64_t StatusBoard::rejected() const {
  std::uint64_t n = rejected_;
  for (const auto& e : entries_) n += e->foreign;
  return n;
}

void StatusBoard::attach(Node& n) {
  for (auto& e : entries_) n.attach(e->condition());
}

int StatusBoard::poll(const OnSample& on_sample) {
  int n = 0;
  for (auto& e : entries_) {
    msg::ServiceHealth h;
    std::function<void(const FieldSink&)> visit;
    while (e->take(&h, &visit)) {
      ++n;
      const std::string why = check(h);
      if (!why.empty()) {
        // A status that fails validation moves no barrier and is not recorded.
        ++rejected_;
        if (rejected_ <= 10 || rejected_ % 1000 == 0) {
          spdlog::warn("rejected a status of {}: {} ({} rejected so far)", e->service, why,
                       rejected_);
        }
        continue;
      }
      const auto it = latest_.find(e->service);
      if (it == latest_.end() || it->second.service_state() != h.service_state()) {
        spdlog::debug("status: {} is {}", e->service,
                      to_string(static_cast<ServiceState>(h.service_state())));
      }
      latest_[e->service] = h;
      if (on_sample) on_sample(e->service, h, visit);
    }
  }
  return n;
}

std::optional<msg::ServiceHealth> StatusBoard::latest(const std::string& service) const {
  const auto it = latest_.find(service);
  if (it == latest_.end()) return std::nullopt;
  return it->second;
}

bool StatusBoard::at_least(const std::string& service, ServiceState s) const {
  const auto h = latest(service);
  if (!h) return false;
  return rank(static_cast<ServiceState>(h->service_state())) >= rank(s);
}

int StatusBoard::matched(const std::string& service) const {
  for (const auto& e : entries_) {
    if (e->service == service) return e->matched();
  }
  return 0;
}

void start_node(Node& node, StatusBoard& board, std::function<void()> publish_status) {
  board.attach(node);
  node.set_status_publisher(std::move(publish_status));
  set_stop_handler([&node] { node.request_stop(); });
}

}  // namespace gustguard::dds
