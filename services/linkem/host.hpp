#pragma once
// The emulator's dealings with the host: entering a network namespace (and refusing the
// machine's own), checking a device, running iptables and tc, the monotonic clock.
#include <cstdint>
#include <string>
#include <vector>

namespace gustguard::linkem {

std::int64_t mono_ns();  // CLOCK_MONOTONIC [ns]

// Enters the network namespace /run/netns/<name> (this thread and everything it starts). Throws
// std::runtime_error when it does not exist or is the machine's own (that of pid 1).
void enter_netns(const std::string& name);
// Throws std::runtime_error unless the current namespace has a device `dev` that is a veth.
void check_veth(const std::string& dev);

// Runs argv (PATH lookup) to the end with signals unblocked; returns its exit code (128 + signal
// if killed, 127 if it could not start), stdout and stderr in *out.
int run_command(const std::vector<std::string>& argv, std::string* out = nullptr);
bool have_command(const std::string& exe);

}  // namespace gustguard::linkem
