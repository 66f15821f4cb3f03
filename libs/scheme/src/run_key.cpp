#include "gustguard/scheme/run_key.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace gustguard::scheme {

namespace {
constexpr const char* kClaimPrefix = "gg-run-key-1 ";  // "gg-run-key-1 <role> <16 hex digits>"

std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t rotl(std::uint64_t x, int b) { return (x << b) | (x >> (64 - b)); }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}
}  // namespace

std::uint64_t siphash24(const std::array<std::uint8_t, 16>& key, const std::uint8_t* in,
                        std::size_t n) {
  const std::uint64_t k0 = load64(key.data()), k1 = load64(key.data() + 8);
  std::uint64_t v0 = 0x736f6d6570736575ULL ^ k0, v1 = 0x646f72616e646f6dULL ^ k1,
                v2 = 0x6c7967656e657261ULL ^ k0, v3 = 0x7465646279746573ULL ^ k1;
  const auto round = [&] {
    v0 += v1;
    v1 = rotl(v1, 13);
    v1 ^= v0;
    v0 = rotl(v0, 32);
    v2 += v3;
    v3 = rotl(v3, 16);
    v3 ^= v2;
    v0 += v3;
    v3 = rotl(v3, 21);
    v3 ^= v0;
    v2 += v1;
    v1 = rotl(v1, 17);
    v1 ^= v2;
    v2 = rotl(v2, 32);
  };
  const std::size_t whole = n - n % 8;
  for (std::size_t i = 0; i < whole; i += 8) {
    const std::uint64_t m = load64(in + i);
    v3 ^= m;
    round();
    round();
    v0 ^= m;
  }
  std::uint64_t b = static_cast<std::uint64_t>(n) << 56;
  for (std::size_t i = 0; i < n % 8; ++i) b |= static_cast<std::uint64_t>(in[whole + i]) << (8 * i);
  v3 ^= b;
  round();
  round();
  v0 ^= b;
  v2 ^= 0xff;
  for (int i = 0; i < 4; ++i) round();
  return v0 ^ v1 ^ v2 ^ v3;
}

RunKey RunKey::parse(const std::string& h, const std::string& source) {
  if (h.size() != 32) {
    throw std::invalid_argument(source + ": expected a run key of 32 hex digits (128 bits), got " +
                                std::to_string(h.size()) + " characters");
  }
  std::array<std::uint8_t, 16> k{};
  for (std::size_t i = 0; i < 16; ++i) {
    const int hi = hex_digit(h[2 * i]), lo = hex_digit(h[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      throw std::invalid_argument(source + ": expected a run key of 32 hex digits, character " +
                                  std::to_string(hi < 0 ? 2 * i + 1 : 2 * i + 2) + " is not one");
    }
    k[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return RunKey(k);
}

std::optional<RunKey> RunKey::from_env() {
  const char* v = std::getenv("GUSTGUARD_RUN_KEY");
  if (v == nullptr || *v == '\0') return std::nullopt;
  return parse(v, "GUSTGUARD_RUN_KEY");
}

std::string RunKey::random_hex() {
  std::array<std::uint8_t, 16> k{};
  std::ifstream in("/dev/urandom", std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(k.data()), k.size()))
    throw std::runtime_error("/dev/urandom: cannot read 16 bytes for a run key");
  return hex(k.data(), k.size());
}

std::uint64_t RunKey::tag(const std::string& role, const ParticipantPrefix& p) const {
  const std::string head = kClaimPrefix;
  std::vector<std::uint8_t> m(head.begin(), head.end());
  m.insert(m.end(), role.begin(), role.end());
  m.push_back(0);  // the role ends here: no role is a prefix of another's message
  m.insert(m.end(), p.begin(), p.end());
  return siphash24(k_, m.data(), m.size());
}

std::string RunKey::partition() const {
  static constexpr char kLabel[] = "gg-run-partition-1";
  const std::uint64_t t =
      siphash24(k_, reinterpret_cast<const std::uint8_t*>(kLabel), sizeof kLabel - 1);
  std::uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(t >> (8 * i));
  return "gustguard-run-" + hex(b, 8);
}

std::string RunKey::claim(const std::string& role, const ParticipantPrefix& p) const {
  const std::uint64_t t = tag(role, p);
  std::uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(t >> (8 * i));
  return std::string(kClaimPrefix) + role + " " + hex(b, 8);
}

std::optional<std::string> RunKey::verify(const std::string& c, const ParticipantPrefix& p) const {
  const std::string head = kClaimPrefix;
  if (c.size() < head.size() + 2 + 16 || c.compare(0, head.size(), head) != 0) return std::nullopt;
  const std::size_t sp = c.rfind(' ');
  if (sp <= head.size() || c.size() - sp - 1 != 16) return std::nullopt;
  const std::string role = c.substr(head.size(), sp - head.size());
  if (role.find(' ') != std::string::npos || role.find('\0') != std::string::npos)
    return std::nullopt;
  // Compared whole, not digit by digit: the time taken tells nothing about the right tag.
  const std::string want = claim(role, p);
  unsigned diff = want.size() ^ c.size();
  for (std::size_t i = 0; i < want.size() && i < c.size(); ++i)
    diff |= static_cast<unsigned char>(want[i] ^ c[i]);
  if (diff != 0) return std::nullopt;
  return role;
}

}  // namespace gustguard::scheme
