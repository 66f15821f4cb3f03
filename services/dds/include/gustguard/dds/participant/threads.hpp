#pragma once
// Where a realtime service's threads run (docs/architecture.md, "Pinning"; decision 0028): the
// loop's thread keeps the SCHED_FIFO priority and CPU that service_main gave the process; the
// others leave them.

namespace gustguard::dds {

// The journal thread leaves SCHED_FIFO (inherited from a realtime service) for normal priority
// and may run on every CPU: it competes with other programs, never with the control loop.
void journal_thread_to_normal_priority();

// Called by the loop's thread once its DDS entities exist (Node::set_state, at ready or running):
// every other thread of the process still on SCHED_FIFO, which it inherited from the loop (Fast
// DDS's receive, event and flow threads, which also run indi's and the worker's inline
// handlers), goes to SCHED_RR one below the loop's priority, on any CPU. The loop preempts them,
// they keep the service's place among the others, and threads of one priority take turns: at
// the loop's own FIFO priority on the loop's CPU, one busy middleware thread kept the loop and the
// others of its priority off the CPU for good (decision 0028). Returns how many threads moved.
int middleware_threads_below_the_loop();

}  // namespace gustguard::dds
