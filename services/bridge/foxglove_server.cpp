#include "foxglove_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/evp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace gustguard::view {

namespace {

constexpr std::size_t kMaxRequest = 16 * 1024;     // [bytes] an HTTP request's head
constexpr std::size_t kMaxFrame = 1 << 20;         // [bytes] a client's WebSocket frame
constexpr std::size_t kOutHighWater = 256 * 1024;  // [bytes] queued to a socket at most
constexpr int kLiveSendBuffer = 32 * 1024;  // [bytes] SO_SNDBUF of a client that set a max age
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr const char* kWsGuid = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";  // RFC 6455, 1.3

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::string accept_key(const std::string& key) {
  const std::string in = key + kWsGuid;
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(in.data(), in.size(), md, &n, EVP_sha1(), nullptr);
  unsigned char b64[64];
  const int len = EVP_EncodeBlock(b64, md, static_cast<int>(n));
  return std::string(reinterpret_cast<char*>(b64), static_cast<std::size_t>(len));
}

// One unmasked server frame (FIN set).
void append_frame(std::string& out, std::uint8_t opcode, const char* data, std::size_t n,
                  const char* prefix = nullptr, std::size_t prefix_n = 0) {
  const std::size_t len = n + prefix_n;
  out += static_cast<char>(0x80 | opcode);
  if (len < 126) {
    out += static_cast<char>(len);
  } else if (len < 65536) {
    out += static_cast<char>(126);
    out += static_cast<char>((len >> 8) & 0xff);
    out += static_cast<char>(len & 0xff);
  } else {
    out += static_cast<char>(127);
    for (int i = 7; i >= 0; --i)
      out += static_cast<char>((static_cast<std::uint64_t>(len) >> (8 * i)) & 0xff);
  }
  if (prefix_n) out.append(prefix, prefix_n);
  out.append(data, n);
}
void append_text(std::string& out, const std::string& s) {
  append_frame(out, 0x1, s.data(), s.size());
}

const char* content_type(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

std::string http_response(int code, const char* reason, const char* type, const std::string& body) {
  std::ostringstream o;
  o << "HTTP/1.1 " << code << ' ' << reason << "\r\nContent-Type: " << type
    << "\r\nContent-Length: " << body.size()
    << "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n"
    << body;
  return o.str();
}

}  // namespace

struct FoxgloveServer::Client {
  int fd = -1;
  std::string peer;
  bool ws = false;
  bool closing = false;  // close once `out` is written
  std::string in, out;
  std::string fragments;  // a fragmented text message so far
  // Under m_: subscriptions and the queue publish() fills.
  struct Item {
    std::uint32_t sub;
    std::uint64_t log_ns;
    std::shared_ptr<const std::string> payload;
    std::chrono::steady_clock::time_point queued;
  };
  std::map<std::uint32_t, std::uint32_t> subs;  // subscription id -> channel id
  std::vector<std::int64_t> sub_of;             // channel id -> subscription id, -1 none
  // Per channel id, what its subscription asked for: the least interval between two messages
  // [s] (0: every one) and when the last went; the longest wait in the queue [s] (0: no limit).
  std::vector<double> min_interval_s, max_age_s;
  std::vector<std::chrono::steady_clock::time_point> last_queued;
  std::deque<Item> queue;
  std::uint64_t dropped = 0, decimated = 0;
  bool live = false;  // some subscription set a max age: small buffers on the way out
  std::size_t out_high_water() const {
    return live ? static_cast<std::size_t>(kLiveSendBuffer) : kOutHighWater;
  }
};

FoxgloveServer::FoxgloveServer(const Options& opt, std::vector<Channel> channels)
    : opt_(opt), channels_(std::move(channels)) {
  std::uint32_t max_id = 0;
  for (const auto& c : channels_) max_id = std::max(max_id, c.id);
  subscribers_ = std::vector<std::atomic<int>>(max_id + 1);
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(opt_.port));
  if (inet_pton(AF_INET, opt_.address.c_str(), &a.sin_addr) != 1) {
    close(listen_fd_);
    throw std::runtime_error("--address " + opt_.address + ": not an IPv4 address");
  }
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      listen(listen_fd_, 16) != 0) {
    const std::string why = std::strerror(errno);
    close(listen_fd_);
    throw std::runtime_error("cannot listen on " + opt_.address + ":" + std::to_string(opt_.port) +
                             ": " + why);
  }
  socklen_t len = sizeof a;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  thread_ = std::thread([this] { loop(); });
}

FoxgloveServer::~FoxgloveServer() {
  stop_.store(true);
  wake_pending_.store(false);
  wake();
  if (thread_.joinable()) thread_.join();
  for (auto& [fd, _] : clients_) close(fd);
  close(listen_fd_);
  close(wake_fd_);
}

bool FoxgloveServer::subscribed(std::uint32_t channel) const {
  return channel < subscribers_.size() && subscribers_[channel].load(std::memory_order_relaxed) > 0;
}

void FoxgloveServer::publish(std::uint32_t channel, std::uint64_t log_ns,
                             std::shared_ptr<const std::string> payload, bool last) {
  if (!subscribed(channel)) return;
  const auto now = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> l(m_);
    for (auto& [_, c] : clients_) {
      if (!c->ws || channel >= c->sub_of.size() || c->sub_of[channel] < 0) continue;
      const double every = c->min_interval_s[channel];
      if (every > 0.0 && !last &&
          std::chrono::duration<double>(now - c->last_queued[channel]).count() < every) {
        ++c->decimated;
        continue;
      }
      c->last_queued[channel] = now;
      if (c->queue.size() >= opt_.queue) {
        c->queue.pop_front();
        ++c->dropped;
        dropped_.fetch_add(1, std::memory_order_relaxed);
      }
      c->queue.push_back({static_cast<std::uint32_t>(c->sub_of[channel]), log_ns, payload, now});
    }
  }
  wake();
}

void FoxgloveServer::wake() {
  if (wake_pending_.exchange(true)) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = write(wake_fd_, &one, sizeof one);
}

FoxgloveServer::Stats FoxgloveServer::stats() const {
  Stats s;
  {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& [_, c] : clients_) s.clients += c->ws ? 1 : 0;
  }
  s.sent = sent_.load();
  s.dropped = dropped_.load();
  s.http = http_.load();
  return s;
}

void FoxgloveServer::loop() {
  std::vector<pollfd> fds;
  while (!stop_.load()) {
    fds.clear();
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({wake_fd_, POLLIN, 0});
    {
      std::lock_guard<std::mutex> l(m_);
      for (const auto& [fd, c] : clients_) {
        short ev = POLLIN;
        if (!c->out.empty() || (!c->queue.empty() && c->ws)) ev |= POLLOUT;
        fds.push_back({fd, ev, 0});
      }
    }
    if (poll(fds.data(), fds.size(), 200) < 0 && errno != EINTR) {
      spdlog::error("bridge: poll: {}", std::strerror(errno));
      return;
    }
    if (stop_.load()) return;
    if (fds[1].revents & POLLIN) {
      std::uint64_t n;
      [[maybe_unused]] const auto r = read(wake_fd_, &n, sizeof n);
      wake_pending_.store(false);
    }
    if (fds[0].revents & POLLIN) accept_clients();
    std::vector<int> gone;
    for (std::size_t i = 2; i < fds.size(); ++i) {
      auto it = clients_.find(fds[i].fd);
      if (it == clients_.end()) continue;
      Client& c = *it->second;
      bool ok = true;
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) ok = on_readable(c);
      if (ok) ok = flush(c);
      if (!ok) gone.push_back(fds[i].fd);
    }
    // Clients with queued messages whose socket was not polled for writing yet.
    for (auto& [fd, c] : clients_) {
      if (std::find(gone.begin(), gone.end(), fd) == gone.end() && c->ws && c->out.empty() &&
          !flush(*c))
        gone.push_back(fd);
    }
    for (int fd : gone) {
      std::unique_ptr<Client> c;
      {
        std::lock_guard<std::mutex> l(m_);
        auto it = clients_.find(fd);
        if (it == clients_.end()) continue;
        c = std::move(it->second);
        clients_.erase(it);
        for (const auto& [_, ch] : c->subs) subscribers_[ch].fetch_sub(1);
      }
      if (c->ws)
        spdlog::info("bridge: client {} left ({} messages dropped for it, {} decimated)", c->peer,
                     c->dropped, c->decimated);
      close(fd);
    }
  }
}

void FoxgloveServer::accept_clients() {
  for (;;) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    const int fd =
        accept4(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    auto c = std::make_unique<Client>();
    c->fd = fd;
    char ip[INET_ADDRSTRLEN] = "?";
    inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
    c->peer = std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
    c->sub_of.assign(subscribers_.size(), -1);
    c->min_interval_s.assign(subscribers_.size(), 0.0);
    c->max_age_s.assign(subscribers_.size(), 0.0);
    c->last_queued.assign(subscribers_.size(), std::chrono::steady_clock::time_point{});
    std::lock_guard<std::mutex> l(m_);
    clients_[fd] = std::move(c);
  }
}

bool FoxgloveServer::on_readable(Client& c) {
  char buf[16384];
  for (;;) {
    const ssize_t n = recv(c.fd, buf, sizeof buf, 0);
    if (n == 0) return false;
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return false;
    }
    c.in.append(buf, static_cast<std::size_t>(n));
  }
  if (c.closing) return true;
  if (!c.ws) {
    const auto end = c.in.find("\r\n\r\n");
    if (end == std::string::npos) {
      if (c.in.size() > kMaxRequest) {
        c.out += http_response(431, "Request Header Fields Too Large", "text/plain", "too large\n");
        c.closing = true;
      }
      return true;
    }
    const std::string req = c.in.substr(0, end + 4);
    c.in.erase(0, end + 4);
    if (!on_http_request(c, req)) return false;
    if (!c.ws) return true;
  }
  return on_ws_frames(c);
}

bool FoxgloveServer::on_http_request(Client& c, const std::string& req) {
  http_.fetch_add(1);
  std::istringstream in(req);
  std::string line, method, target, version;
  std::getline(in, line);
  std::istringstream(line) >> method >> target >> version;
  std::map<std::string, std::string> h;
  while (std::getline(in, line) && line != "\r") {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    h[lower(trim(line.substr(0, colon)))] = trim(line.substr(colon + 1));
  }
  c.closing = true;  // plain HTTP: one request per connection
  if (method != "GET") {
    c.out += http_response(405, "Method Not Allowed", "text/plain", "GET only\n");
    return true;
  }
  if (lower(h["upgrade"]) == "websocket") {
    bool offered = false;
    std::istringstream protos(h["sec-websocket-protocol"]);
    for (std::string p; std::getline(protos, p, ',');) offered = offered || trim(p) == kSubprotocol;
    if (!offered || h["sec-websocket-key"].empty()) {
      c.out += http_response(
          400, "Bad Request", "text/plain",
          std::string("a WebSocket client must offer the subprotocol ") + kSubprotocol + "\n");
      return true;
    }
    c.closing = false;
    c.out +=
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Accept: " +
        accept_key(h["sec-websocket-key"]) + "\r\nSec-WebSocket-Protocol: " + kSubprotocol +
        "\r\n\r\n";
    nlohmann::json info = {
        {"op", "serverInfo"},
        {"name", opt_.name},
        {"capabilities", nlohmann::json::array()},
        {"supportedEncodings", nlohmann::json::array()},
        {"metadata", nlohmann::json::object()},
        {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}};
    append_text(c.out, info.dump());
    nlohmann::json adv = {{"op", "advertise"}, {"channels", nlohmann::json::array()}};
    for (const auto& ch : channels_) {
      adv["channels"].push_back({{"id", ch.id},
                                 {"topic", ch.topic},
                                 {"encoding", "json"},
                                 {"schemaName", ch.schema_name},
                                 {"schema", ch.schema},
                                 {"schemaEncoding", "jsonschema"}});
    }
    append_text(c.out, adv.dump());
    {
      std::lock_guard<std::mutex> l(m_);
      c.ws = true;
    }
    spdlog::info("bridge: client {} connected", c.peer);
    return true;
  }
  // A static file of web_root; "/" is index.html; no path outside it.
  std::string path = target.substr(0, target.find_first_of("?#"));
  if (path.empty() || path == "/") path = "/index.html";
  if (opt_.web_root.empty() || path.find("..") != std::string::npos || path[0] != '/') {
    c.out += http_response(404, "Not Found", "text/plain", "not found\n");
    return true;
  }
  std::ifstream f(opt_.web_root + path, std::ios::binary);
  if (!f || std::filesystem::is_directory(opt_.web_root + path)) {
    c.out += http_response(404, "Not Found", "text/plain", "not found: " + path + "\n");
    return true;
  }
  std::ostringstream body;
  body << f.rdbuf();
  c.out += http_response(200, "OK", content_type(path), body.str());
  return true;
}

bool FoxgloveServer::on_ws_frames(Client& c) {
  for (;;) {
    if (c.in.size() < 2) return true;
    const auto* p = reinterpret_cast<const unsigned char*>(c.in.data());
    const bool fin = p[0] & 0x80;
    const int op = p[0] & 0x0f;
    const bool masked = p[1] & 0x80;
    std::uint64_t len = p[1] & 0x7f;
    std::size_t pos = 2;
    if (len == 126) {
      if (c.in.size() < 4) return true;
      len = (std::uint64_t{p[2]} << 8) | p[3];
      pos = 4;
    } else if (len == 127) {
      if (c.in.size() < 10) return true;
      len = 0;
      for (int i = 0; i < 8; ++i) len = (len << 8) | p[2 + i];
      pos = 10;
    }
    if (!masked || len > kMaxFrame) return false;  // RFC 6455 5.1: a client masks every frame
    if (c.in.size() < pos + 4 + len) return true;
    const unsigned char* mask = p + pos;
    std::string data(c.in.data() + pos + 4, len);
    for (std::size_t i = 0; i < data.size(); ++i)
      data[i] = static_cast<char>(data[i] ^ mask[i % 4]);
    c.in.erase(0, pos + 4 + len);
    switch (op) {
      case 0x0:  // continuation
      case 0x1:  // text
        c.fragments += data;
        if (c.fragments.size() > kMaxFrame) return false;
        if (fin) {
          on_text(c, c.fragments);
          c.fragments.clear();
        }
        break;
      case 0x8:  // close: answer it, then close
        append_frame(c.out, 0x8, data.data(), std::min<std::size_t>(data.size(), 2));
        c.closing = true;
        return true;
      case 0x9:  // ping
        append_frame(c.out, 0xA, data.data(), data.size());
        break;
      default:  // pong, binary (no client channels advertised): ignored
        break;
    }
  }
}

void FoxgloveServer::on_text(Client& c, const std::string& text) {
  auto status = [&](int level, const std::string& message) {
    append_text(c.out,
                nlohmann::json({{"op", "status"}, {"level", level}, {"message", message}}).dump());
  };
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
    status(2, "not a JSON object with an op");
    return;
  }
  const std::string op = j["op"];
  std::lock_guard<std::mutex> l(m_);
  if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
    for (const auto& s : j["subscriptions"]) {
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
          !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned()) {
        status(2, "subscribe: each subscription needs an unsigned id and channelId");
        continue;
      }
      const auto id = s["id"].get<std::uint32_t>();
      const auto ch = s["channelId"].get<std::uint32_t>();
      const bool known = std::any_of(channels_.begin(), channels_.end(),
                                     [&](const Channel& x) { return x.id == ch; });
      if (!known) {
        status(1, "subscribe: no channel " + std::to_string(ch));
        continue;
      }
      if (c.subs.count(id) || c.sub_of[ch] >= 0) {
        status(1, "subscribe: subscription " + std::to_string(id) + " or channel " +
                      std::to_string(ch) + " already subscribed");
        continue;
      }
      // gustguard's own fields (publish()): a rate and an age the page asks for.
      auto positive = [&](const char* key, double* out) {
        if (!s.contains(key)) return true;
        if (!s[key].is_number() || !(s[key].get<double>() > 0.0)) {
          status(2, std::string("subscribe: ") + key + " must be a number > 0");
          return false;
        }
        *out = s[key].get<double>();
        return true;
      };
      double rate_hz = 0.0, age_ms = 0.0;
      if (!positive("gustguard_max_rate_hz", &rate_hz) ||
          !positive("gustguard_max_age_ms", &age_ms))
        continue;
      c.subs[id] = ch;
      c.sub_of[ch] = id;
      c.min_interval_s[ch] = rate_hz > 0.0 ? 1.0 / rate_hz : 0.0;
      c.max_age_s[ch] = age_ms * 1e-3;
      if (age_ms > 0.0) {
        // What the kernel holds for this socket is a queue too: kept to a few frames' worth.
        const int bytes = kLiveSendBuffer;
        setsockopt(c.fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
        c.live = true;
      }
      subscribers_[ch].fetch_add(1);
    }
  } else if (op == "unsubscribe" && j.contains("subscriptionIds") &&
             j["subscriptionIds"].is_array()) {
    for (const auto& s : j["subscriptionIds"]) {
      if (!s.is_number_unsigned()) continue;
      const auto it = c.subs.find(s.get<std::uint32_t>());
      if (it == c.subs.end()) continue;
      c.sub_of[it->second] = -1;
      c.min_interval_s[it->second] = 0.0;
      c.max_age_s[it->second] = 0.0;
      subscribers_[it->second].fetch_sub(1);
      const std::uint32_t sub = it->first;
      c.subs.erase(it);
      std::erase_if(c.queue, [&](const Client::Item& m) { return m.sub == sub; });
    }
  } else {
    status(1, "op '" + op + "' is not supported by this server");
  }
}

bool FoxgloveServer::flush(Client& c) {
  if (c.ws && c.out.size() < c.out_high_water()) {
    std::deque<Client::Item> items;
    {
      std::lock_guard<std::mutex> l(m_);
      const auto now = std::chrono::steady_clock::now();
      while (!c.queue.empty() && c.out.size() + 64 * items.size() < c.out_high_water()) {
        Client::Item m = std::move(c.queue.front());
        c.queue.pop_front();
        const auto ch = c.subs.find(m.sub);
        const double age = ch == c.subs.end() ? 0.0 : c.max_age_s[ch->second];
        if (age > 0.0 && std::chrono::duration<double>(now - m.queued).count() > age) {
          ++c.dropped;
          dropped_.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        items.push_back(std::move(m));
        if (items.size() >= 256) break;
      }
    }
    for (const auto& m : items) {
      char prefix[13];
      prefix[0] = 0x01;  // MESSAGE_DATA
      for (int i = 0; i < 4; ++i) prefix[1 + i] = static_cast<char>((m.sub >> (8 * i)) & 0xff);
      for (int i = 0; i < 8; ++i) prefix[5 + i] = static_cast<char>((m.log_ns >> (8 * i)) & 0xff);
      append_frame(c.out, 0x2, m.payload->data(), m.payload->size(), prefix, sizeof prefix);
    }
    sent_.fetch_add(items.size(), std::memory_order_relaxed);
  }
  while (!c.out.empty()) {
    const ssize_t n = send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
      if (errno == EINTR) continue;
      return false;
    }
    c.out.erase(0, static_cast<std::size_t>(n));
  }
  return !c.closing;
}

}  // namespace gustguard::view
