#include "gustguard/linkem/netem.hpp"

#include <cstdio>
#include <regex>

namespace gustguard::linkem {

namespace {
std::string fixed3(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}
Argv tc(const std::string& netns) { return {"tc", "-n", netns}; }
Argv cat(Argv a, const Argv& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

Argv netem_args(const LinkConfig& c, bool cut) {
  // limit: packets netem may hold (its default, 1000, is 0.5 s of a busy run's traffic).
  Argv a = {"netem", "limit", "100000", "delay", fixed3(c.delay_ms) + "ms"};
  if (c.jitter_ms > 0.0) a.push_back(fixed3(c.jitter_ms) + "ms");
  const double loss = cut ? 100.0 : c.loss_pct;
  if (loss > 0.0) {
    for (const auto& s : {std::string("loss"), std::string("random"), fixed3(loss) + "%"})
      a.push_back(s);
  }
  return a;
}

std::vector<Argv> netem_setup(const std::string& netns, const std::string& dev,
                              const LinkConfig& c) {
  return {
      cat(tc(netns), {"qdisc", "add",     "dev", dev, "root", "handle", "1:", "prio", "bands",
                      "3",     "priomap", "1",   "1", "1",    "1",      "1",  "1",    "1",
                      "1",     "1",       "1",   "1", "1",    "1",      "1",  "1",    "1"}),
      cat(cat(tc(netns), {"qdisc", "add", "dev", dev, "parent", "1:3", "handle", "30:"}),
          netem_args(c, false)),
      cat(tc(netns), {"filter", "add", "dev", dev, "parent", "1:", "protocol", "ip", "prio", "1",
                      "u32", "match", "ip", "protocol", "17", "0xff", "flowid", "1:3"}),
  };
}

Argv netem_change(const std::string& netns, const std::string& dev, const LinkConfig& c, bool cut) {
  return cat(cat(tc(netns), {"qdisc", "change", "dev", dev, "parent", "1:3", "handle", "30:"}),
             netem_args(c, cut));
}

Argv netem_teardown(const std::string& netns, const std::string& dev) {
  return cat(tc(netns), {"qdisc", "del", "dev", dev, "root"});
}

Argv netem_stats(const std::string& netns, const std::string& dev) {
  return cat(tc(netns), {"-s", "qdisc", "show", "dev", dev, "parent", "1:3"});
}

NetemStats parse_netem_stats(const std::string& out) {
  NetemStats s;
  static const std::regex re(
      R"(qdisc netem[^\n]*\n\s*Sent ([0-9]+) bytes ([0-9]+) pkt \(dropped ([0-9]+))");
  std::smatch m;
  if (std::regex_search(out, m, re)) {
    s.found = true;
    s.bytes = std::stoull(m[1].str());
    s.packets = std::stoull(m[2].str());
    s.dropped = std::stoull(m[3].str());
  }
  return s;
}

}  // namespace gustguard::linkem
