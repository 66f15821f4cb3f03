#pragma once
// How a service is told to stop, and how it ends when its DDS entities will not go: SIGINT and
// SIGTERM taken on a thread of their own (a stop request then runs in a normal thread context),
// the launcher watched (GUSTGUARD_PARENT_PID: with it gone, the service stops as on SIGTERM), and
// the teardown watchdog.
#include <chrono>
#include <functional>
#include <thread>

namespace gustguard::dds {

// Called on the signal thread when SIGINT or SIGTERM arrives (set it to the node's request_stop).
void set_stop_handler(std::function<void()> f);
bool stop_signalled();

// Blocks SIGINT, SIGTERM (and SIGUSR2, its own wake-up) in the calling thread, which every thread
// made after it inherits (so call it before any DDS thread exists), starts watching the launcher
// and returns the thread that takes them.
std::thread start_signal_thread();
// Wakes the signal thread and joins it.
void stop_signal_thread(std::thread& t);

// The service's work is done with exit code `rc`; what follows is the deletion of its DDS entities.
// If that takes longer than kTeardownLimit, the process logs it and exits with `rc` at once:
// Fast DDS 2.9 was seen to hang for more than 30 s deleting a writer after all its readers
// stopped at the same moment (architecture.md, "Tests"). Every service's main() calls it through
// run_service(svc) (service_main.hpp). With the launcher gone (GUSTGUARD_PARENT_PID) the limit is
// 500 ms: the service must be gone within a second of it.
inline constexpr std::chrono::milliseconds kTeardownLimit{2000};
void teardown_begins(int rc);
// The DDS entities are gone: the watchdog (if teardown_begins started it) ends and is joined.
void teardown_ends();

}  // namespace gustguard::dds
