#include "replay.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "bridge_service.hpp"
#include "foxglove_server.hpp"
#include "log_db_reader.hpp"

namespace gustguard::view {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// The live bridge's channel id of a topic: its place in topics(), from 1.
std::uint32_t channel_id(const TopicInfo* t) {
  return static_cast<std::uint32_t>(t - topics().data()) + 1;
}
}  // namespace

int replay(const ReplayOptions& o) {
  try {
    const LogDb db(o.run_dir);
    const std::vector<const TopicInfo*> present = db.present();
    std::vector<FoxgloveServer::Channel> channels;
    for (const TopicInfo* t : present)
      channels.push_back({channel_id(t), t->topic, t->schema_name, json_schema(*t)});
    FoxgloveServer::Options so;
    so.address = o.address;
    so.port = o.port;
    so.queue = o.queue;
    so.web_root = web_root(o.web_root);
    so.name = "gustguard-bridge (replay of " + o.run_dir + ")";
    FoxgloveServer server(so, std::move(channels));
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::printf(
        "gustguard-bridge: replay of %s (x%g) on ws://%s:%d (foxglove.websocket.v1), page "
        "http://%s:%d/\n",
        db.path().c_str(), o.speed, o.address.c_str(), server.port(), o.address.c_str(),
        server.port());
    std::fflush(stdout);
    auto anyone = [&] {
      for (const TopicInfo* t : present)
        if (server.subscribed(channel_id(t))) return true;
      return false;
    };
    do {
      while (!g_stop.load() && !anyone())
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (g_stop.load()) break;
      // A client subscribes channel by channel: its other subscriptions come within moments.
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      LogDb::Merged messages(db);
      std::uint64_t first_ns = 0, queued = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (LogMessage m; !g_stop.load() && messages.next(&m);) {
        if (queued == 0) first_ns = m.log_ns;
        const double at_s = 1e-9 * static_cast<double>(m.log_ns - first_ns) / o.speed;
        std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                               std::chrono::duration<double>(at_s)));
        const std::uint32_t ch = channel_id(m.topic);
        if (!server.subscribed(ch)) continue;
        server.publish(ch, m.log_ns, std::make_shared<const std::string>(std::move(m.json)));
        ++queued;
      }
      // What was queued goes out before the next replay or the end (at most 10 s more).
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (server.stats().sent + server.stats().dropped < queued &&
             std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const auto s = server.stats();
      std::printf("gustguard-bridge: replayed %llu messages (sent %llu, dropped %llu)\n",
                  static_cast<unsigned long long>(queued), static_cast<unsigned long long>(s.sent),
                  static_cast<unsigned long long>(s.dropped));
      std::fflush(stdout);
    } while (!o.once && !g_stop.load());
    return 0;
  } catch (const BadRunDir& e) {
    std::fprintf(stderr, "gustguard-bridge: --replay: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gustguard-bridge: --replay: %s\n", e.what());
    return 1;
  }
}

}  // namespace gustguard::view
