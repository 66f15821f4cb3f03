#pragma once
// The end of a service's run. A reliable writer's history holds every sample a reader has not
// acknowledged yet and goes with the participant; the logger runs at nice 19 and, on a busy
// machine, can be seconds behind the control loop (fault.Supervision.LoggerStalledInLockstep-
// LosesNothing). So a service waits for its readers as long as the logger shows progress.
#include <chrono>
#include <functional>

#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/status_board.hpp"

namespace gustguard::dds {

// Until `acked(slice)` holds (every writer acknowledged by every matched reader, each waited for
// at most `slice`): while the logger's status on `board` (null, or no logger on it: no progress
// seen) shows its samples_in growing, at most `limit`, giving up after kNoProgress without; after
// a stop request, one wait of 150 ms (the exit must stay within a second). Logs what it did;
// returns whether everything was acknowledged.
inline constexpr std::chrono::seconds kNoProgress{5};
// indi, the worker and the bound monitor: within launch.sh's 15 s for a service after the plant.
inline constexpr std::chrono::seconds kConsumerAckLimit{10};
// The plant, the last to go: as long as launch.sh waits for the logger's outputs.
inline constexpr std::chrono::seconds kPlantAckLimit{120};
bool wait_for_readers(Node& node, StatusBoard* board, std::chrono::seconds limit,
                      const std::function<bool(std::chrono::milliseconds slice)>& acked);

}  // namespace gustguard::dds
