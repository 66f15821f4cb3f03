#pragma once
// The tc command lines of the netem backend (used where the kernel has sch_netem): on the egress
// of one device, a prio qdisc whose third band is a netem qdisc and a u32 filter that sends UDP
// (IP protocol 17) there; every other packet (ARP, ...) takes band 2 unchanged. A cut is the same
// netem with 100 % loss. Each command is an argv for `tc -n NETNS ...`.
#include <string>
#include <vector>

#include "gustguard/linkem/link_model.hpp"

namespace gustguard::linkem {

using Argv = std::vector<std::string>;

// netem's arguments for `c` ("delay 10.000ms 2.000ms loss random 5.000%", "limit" first).
Argv netem_args(const LinkConfig& c, bool cut);
std::vector<Argv> netem_setup(const std::string& netns, const std::string& dev,
                              const LinkConfig& c);
Argv netem_change(const std::string& netns, const std::string& dev, const LinkConfig& c, bool cut);
Argv netem_teardown(const std::string& netns, const std::string& dev);
Argv netem_stats(const std::string& netns, const std::string& dev);

// From `tc -s qdisc show` output: the netem qdisc's "Sent B bytes P pkt (dropped D, ...)".
struct NetemStats {
  bool found = false;
  unsigned long long bytes = 0, packets = 0, dropped = 0;
};
NetemStats parse_netem_stats(const std::string& tc_output);

}  // namespace gustguard::linkem
