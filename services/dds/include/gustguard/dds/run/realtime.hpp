#pragma once
// The realtime settings of a service's process (--nice, --rt-priority, --lock-memory), applied
// before any thread exists: Linux keeps them per thread and new threads inherit them.
#include "gustguard/dds/run/command_line.hpp"

namespace gustguard::dds {

// Nice value, SCHED_FIFO priority, mlockall as `opt` asks, each refusal logged as a warning (the
// service runs without it); logs the CPUs it may run on when launch.sh --pin restricted them.
void apply_realtime_settings(const ServiceOptions& opt);

}  // namespace gustguard::dds
