#pragma once
// The newest status of each service, read from their status topics (reliable, transient-local:
// a late reader still gets the last one). The plant's start barrier, the logger's end-of-run
// detection and gustguard-top all read it.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "gustguard/dds/run/node.hpp"

namespace gustguard::dds {

class StatusBoard {
 public:
  // Called for every status sample taken: service, the common health, and the sample's fields
  // through a visitor (for the logger's tables).
  using FieldValue = std::variant<std::int64_t, double, std::string>;
  using FieldSink = std::function<void(const std::string& name, const FieldValue& v)>;
  using OnSample = std::function<void(const std::string& service, const msg::ServiceHealth& h,
                                      const std::function<void(const FieldSink&)>& visit)>;

  StatusBoard(Participant& p, const std::vector<std::string>& services,
              const std::string& profile = kStatusProfile);
  ~StatusBoard();
  void attach(Node& n);
  // Takes every pending status sample; returns how many.
  int poll(const OnSample& on_sample = {});
  std::optional<msg::ServiceHealth> latest(const std::string& service) const;
  // Services whose newest status is at least `s` (by the order starting < ready < running <
  // finished; failed counts as not).
  bool at_least(const std::string& service, ServiceState s) const;
  // How many writers each status reader has matched (a live service has one).
  int matched(const std::string& service) const;
  // Status samples that failed validation (check(ServiceHealth)) or came from a writer that is
  // not the service's (a forged status): logged, otherwise ignored.
  std::uint64_t rejected() const;

  struct Entry;

 private:
  std::vector<std::unique_ptr<Entry>> entries_;
  std::map<std::string, msg::ServiceHealth> latest_;
  std::uint64_t rejected_ = 0;
};

// The end of a service's constructor, once its readers and writers exist: `board` wakes the node's
// waitset, the node publishes the service's status (`publish_status`, once a second and at each
// state), and SIGINT or SIGTERM stop the node (set_stop_handler).
void start_node(Node& node, StatusBoard& board, std::function<void()> publish_status);

}  // namespace gustguard::dds
