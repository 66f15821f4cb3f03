#pragma once
// The lifecycle every consumer service (indi, nmpc worker, bound monitor) runs: wait on the
// waitset, take inputs, announce "ready" once its outputs have matched, "running" once the plant
// runs, step, and leave at the end of the run, when the plant failed, or when the plant finished
// and no input came for a while (its end-of-run sample was lost).
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/status_board.hpp"

namespace gustguard::dds {

struct ConsumerLoop {
  std::function<void()> take_inputs;
  std::function<bool()> outputs_matched;        // every reader of the service's outputs is there
  std::function<bool()> step;                   // work on what was taken; true: the run is over
  std::function<std::uint64_t()> inputs_taken;  // grows while inputs arrive
  std::function<bool()> pending;                // inputs taken but not yet used (optional)
  std::function<void()> on_end_missing;         // the plant finished, the end never came (optional)
  std::chrono::seconds end_grace{2};
  std::string end_missing_message = "the plant finished but the end-of-run sample never arrived";
};

// The hooks of a service whose input is a queue of states (indi, the worker): inputs arrive while
// `state_r` takes samples, are pending while `states` (guarded by m) is not empty, and an end of
// run that never came sets `end`.
template <class R, class Q>
void follow_states(ConsumerLoop& c, const R& state_r, std::mutex& m, const Q& states, bool& end) {
  c.inputs_taken = [&state_r] { return state_r.taken(); };
  c.pending = [&m, &states] {
    std::lock_guard<std::mutex> l(m);
    return !states.empty();
  };
  c.on_end_missing = [&m, &end] {
    std::lock_guard<std::mutex> l(m);
    end = true;
  };
}

// Runs until the run is over or a stop is requested.
void run_consumer(Node& node, StatusBoard& board, bool closed_loop, const ConsumerLoop& c);

}  // namespace gustguard::dds
