#pragma once
// Where a control tick stands: what every stage is told at a tick, in place of a (tick, seq, t)
// triple whose two integers are easily swapped. At 100 Hz over the 1 kHz plant, seq = 10 tick
// (TickOrder::seq_of); the worker's latency lead solves for a later tick from the same sample.

namespace gustguard::scheme {

struct TickTime {
  long tick = -1;  // control tick k
  long seq = -1;   // the plant sample the tick is taken at
  double t = 0.0;  // [s] simulated time of sample seq
};

}  // namespace gustguard::scheme
