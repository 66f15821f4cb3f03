#pragma once
// gustguard-bridge --replay RUN_DIR: a recorded run (RUN_DIR/log.db) served over the Foxglove
// WebSocket protocol as the live bridge serves a run, paced by the samples' publish stamps
// (--speed X: X times as fast), so the page and Foxglove show it as they show a live one. No DDS.
// The replay starts when a client subscribes and starts again for the next one (--once: a single
// replay, then the server closes its connections and exits).
#include <string>

namespace gustguard::view {

struct ReplayOptions {
  std::string run_dir;
  std::string address = "127.0.0.1";
  int port = 8765;
  std::string web_root;
  double speed = 1.0;
  bool once = false;
  std::size_t queue = 4096;
};

// Exit code: 0, 2 bad input (no log.db, a table without a channel's column), 1 otherwise.
int replay(const ReplayOptions& o);

}  // namespace gustguard::view
