#pragma once
// A small server of the Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1, JSON
// message encoding) and of a directory of static files over HTTP, on one TCP port, on a thread
// of its own.
//
// publish() never waits on a client: it appends to a bounded queue per subscribed client, under
// a mutex held only for that (never across a socket call), and drops that client's oldest
// message when the queue is full (counted per client and in total). A slow or vanished browser
// thus costs the caller a copy of a pointer per message, and the DDS reader behind it never
// waits (it is best effort besides).
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace gustguard::view {

class FoxgloveServer {
 public:
  struct Options {
    std::string address = "127.0.0.1";  // loopback unless asked
    int port = 0;                       // 0: the kernel picks one (port() says which)
    std::size_t queue = 4096;           // [messages] per client before the oldest is dropped
    std::string web_root;               // static files served on GET (empty: none)
    std::string name = "gustguard-bridge";
  };
  struct Channel {
    std::uint32_t id;
    std::string topic, schema_name, schema;  // schema: JSON Schema text
  };
  struct Stats {
    std::uint64_t clients = 0;  // connected WebSocket clients now
    std::uint64_t sent = 0;     // messages written to sockets
    std::uint64_t dropped = 0;  // messages dropped from full queues or past a client's max age
    std::uint64_t http = 0;     // HTTP requests answered
  };

  // Binds and listens (throws std::runtime_error naming the address and port on failure).
  FoxgloveServer(const Options& opt, std::vector<Channel> channels);
  ~FoxgloveServer();  // stops the thread and closes every socket
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  int port() const { return port_; }
  // Whether some client subscribed to `channel` (lets the caller skip encoding). Lock-free.
  bool subscribed(std::uint32_t channel) const;
  // Queues `payload` (JSON) for every client subscribed to `channel`; log_ns: the message's time
  // [ns]; last: the run's last sample (never decimated). Thread-safe; never blocks on a socket.
  // A subscription may ask (fields beyond the protocol's, which other clients do not send) for
  // "gustguard_max_rate_hz": R, at most R messages a second of it, and "gustguard_max_age_ms": A,
  // a message that waited longer than A in the bridge is dropped rather than sent late (a live
  // view wants the newest, not a backlog); the client's socket buffer is then kept small too.
  void publish(std::uint32_t channel, std::uint64_t log_ns,
               std::shared_ptr<const std::string> payload, bool last = false);
  Stats stats() const;

  struct Client;

 private:
  void loop();
  void accept_clients();
  bool on_readable(Client& c);
  bool on_http_request(Client& c, const std::string& req);
  bool on_ws_frames(Client& c);
  void on_text(Client& c, const std::string& text);
  bool flush(Client& c);
  void wake();

  Options opt_;
  std::vector<Channel> channels_;
  int listen_fd_ = -1, wake_fd_ = -1, port_ = 0;
  std::atomic<bool> stop_{false}, wake_pending_{false};
  mutable std::mutex m_;                            // clients_' subscriptions and queues
  std::map<int, std::unique_ptr<Client>> clients_;  // by socket
  std::vector<std::atomic<int>> subscribers_;       // per channel id (ids 0..n-1)
  std::atomic<std::uint64_t> sent_{0}, dropped_{0}, http_{0};
  std::thread thread_;
};

}  // namespace gustguard::view
