// gustguard-linkem: a link emulator for the veth between two network namespaces (the NMPC worker
// "on another host", docs/latency.md). It delays (fixed plus jitter), drops (a percentage) or
// cuts the UDP packets that cross the veth, in one direction or both, and counts what it did.
//
//   gustguard-linkem --netns A --dev VETH_A [--direction both|a_to_b|b_to_a]
//       [--delay-ms D] [--jitter-ms J] [--reorder] [--seed S] [--loss-pct P]
//       [--cut AT:FOR ...] [--cut-for-s L] [--cut-file FILE]
//       [--backend auto|nfqueue|netem] [--peer-netns B --peer-dev VETH_B]
//       [--queue-num Q] [--iptables auto|CMD] [--stats FILE] [--ready-file FILE]
//       [--rt-priority P]
//
// It enters namespace A (never the machine's own) and changes nothing outside A (NFQUEUE) or the
// two veth ends (netem). a_to_b are the packets leaving A through VETH_A, b_to_a those arriving.
// SIGUSR1 cuts the link (for --cut-for-s, or until SIGUSR2), SIGUSR2 restores it; the link is
// also cut while FILE of --cut-file exists and during each --cut window (seconds after start).
// SIGTERM, SIGINT, SIGHUP and the death of the parent process stop it: it removes its rules or
// qdiscs, lets what it holds through, writes the stats file a last time and exits 0.
// Exit codes: 0 stopped cleanly, 1 could not set up, 2 bad options.
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstring>
#include <stdexcept>

#include "emulator.hpp"
#include "gustguard/linkem/netem.hpp"
#include "host.hpp"

namespace gl = gustguard::linkem;

namespace {

// Whether the netem backend can run here: its qdiscs and filter (prio, netem, u32) set up on the
// device and removed again.
bool netem_available(const std::string& netns, const std::string& dev, std::string* why) {
  if (!gl::have_command("tc")) {
    *why = "no tc";
    return false;
  }
  bool ok = true;
  for (const auto& cmd : gl::netem_setup(netns, dev, gl::LinkConfig{})) {
    std::string out;
    if (gl::run_command(cmd, &out) != 0) {
      *why = out.empty() ? "tc failed" : out;
      while (!why->empty() && why->back() == '\n') why->pop_back();
      ok = false;
      break;
    }
  }
  gl::run_command(gl::netem_teardown(netns, dev));
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  gl::Options o;
  std::string log_level = "info";
  CLI::App app("gustguard-linkem: delay, drop or cut the UDP packets crossing a veth");
  app.add_option("--netns", o.netns, "namespace a (ip netns), the one whose veth end is --dev")
      ->required();
  app.add_option("--dev", o.dev, "a's end of the veth pair")->required();
  app.add_option("--direction", o.direction, "both | a_to_b | b_to_a")
      ->check(CLI::IsMember({"both", "a_to_b", "b_to_a"}));
  app.add_option("--delay-ms", o.link.delay_ms, "one-way delay added to each packet [ms]");
  app.add_option("--jitter-ms", o.link.jitter_ms, "each delay is D + U(-J, J) [ms]");
  app.add_flag("--reorder", o.link.reorder, "let jitter reorder packets (default: keep order)");
  app.add_option("--seed", o.link.seed, "seed of the jitter and loss draws");
  app.add_option("--loss-pct", o.link.loss_pct, "packets dropped at random [%]");
  app.add_option("--cut", o.cut_specs, "cut the link AT seconds after start FOR seconds (AT:FOR)");
  app.add_option("--cut-for-s", o.cut_for_s, "a SIGUSR1 cut lasts this long (0: until SIGUSR2)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--cut-file", o.cut_file, "the link is cut while this file exists");
  app.add_option("--backend", o.backend, "auto (netem if the kernel has it) | nfqueue | netem")
      ->check(CLI::IsMember({"auto", "nfqueue", "netem"}));
  app.add_option("--peer-netns", o.peer_netns, "namespace b (netem backend, b_to_a)");
  app.add_option("--peer-dev", o.peer_dev, "b's end of the veth (netem backend, b_to_a)");
  app.add_option("--queue-num", o.queue_num, "NFQUEUE number in namespace a")
      ->check(CLI::Range(0, 65535));
  app.add_option("--iptables", o.iptables,
                 "iptables command; auto: iptables, else iptables-legacy, whichever works here");
  app.add_option("--stats", o.stats_file, "JSON counts, rewritten each second and at exit");
  app.add_option("--ready-file", o.ready_file, "written (our pid) once the link is emulated");
  app.add_option("--rt-priority", o.rt_priority, "SCHED_FIFO priority, 0: normal")
      ->check(CLI::Range(0, 99));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [linkem] [%l] %v");

  o.link.emulate[0] = o.direction != "b_to_a";
  o.link.emulate[1] = o.direction != "a_to_b";
  try {
    gl::validate(o.link);
    gl::CutControl check;
    for (const auto& s : o.cut_specs) gl::add_cut_spec(&check, s, 0);
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  // Stop (cleanly, through the signalfd) with the process that started us.
  const pid_t parent = getppid();
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) return 0;

  try {
    gl::enter_netns(o.netns);
    gl::check_veth(o.dev);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  if (o.backend == "auto") {
    std::string why;
    if (o.link.emulate[1] && (o.peer_netns.empty() || o.peer_dev.empty())) {
      o.backend = "nfqueue";
      spdlog::info("backend nfqueue (netem would need --peer-netns/--peer-dev for b_to_a)");
    } else if (netem_available(o.netns, o.dev, &why)) {
      o.backend = "netem";
    } else {
      o.backend = "nfqueue";
      spdlog::info("backend nfqueue: the netem backend cannot run here ({})", why);
    }
  }

  if (o.backend == "nfqueue" && o.iptables == "auto") {
    std::string out;
    for (const char* cmd : {"iptables", "iptables-legacy"}) {
      if (gl::run_command({cmd, "-w", "-S", "OUTPUT"}, &out) == 0) {
        o.iptables = cmd;
        break;
      }
    }
    if (o.iptables == "auto") {
      spdlog::error("neither iptables nor iptables-legacy works in {}: {}", o.netns, out);
      return 1;
    }
  }

  if (o.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    // RESET_ON_FORK: iptables and tc run at normal priority.
    if (sched_setscheduler(0, SCHED_FIFO | SCHED_RESET_ON_FORK, &sp) != 0)
      spdlog::warn("SCHED_FIFO {}: {}", o.rt_priority, std::strerror(errno));
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) spdlog::warn("mlockall: {}", std::strerror(errno));
  }

  try {
    auto em = o.backend == "netem" ? gl::make_netem(o) : gl::make_nfqueue(o);
    return em->run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
