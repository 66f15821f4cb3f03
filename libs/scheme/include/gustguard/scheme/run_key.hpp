#pragma once
// Who wrote a sample, without DDS Security (docs/security.md, "The run key"). launch.sh gives the
// services of one run a secret 128-bit key (GUSTGUARD_RUN_KEY, 32 hex digits, in their
// environment: never on the network). Each service's participant announces a claim in its
// USER_DATA: its role (plant, indi, nmpc, standby, bound, logger) and a tag, SipHash-2-4 under the
// key of the role and the participant's GUID prefix. A receiver holding the key admits a sample
// only from a writer whose participant proved a role the input expects (WriterGate): a stranger
// has no key, and a claim copied off the wire names another participant's prefix.
// A deliberate attacker who also clones a participant's GUID prefix is not stopped by this; DDS
// Security (launch.sh --secure) is what authenticates participants.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace gustguard::scheme {

// The first 12 bytes of a DDS GUID: the participant's (its writers' GUIDs begin with it).
using ParticipantPrefix = std::array<std::uint8_t, 12>;

// SipHash-2-4 (Aumasson and Bernstein, 2012) of `n` bytes under a 128-bit key.
std::uint64_t siphash24(const std::array<std::uint8_t, 16>& key, const std::uint8_t* data,
                        std::size_t n);

class RunKey {
 public:
  // From 32 hex digits; throws std::invalid_argument naming `source` and what was expected.
  static RunKey parse(const std::string& hex, const std::string& source);
  // From GUSTGUARD_RUN_KEY when it is set and not empty (throws as parse() when malformed).
  static std::optional<RunKey> from_env();
  // 32 fresh hex digits from /dev/urandom (for tools and tests; launch.sh makes its own).
  static std::string random_hex();

  // What a participant of `role` with GUID prefix `p` puts in its USER_DATA.
  std::string claim(const std::string& role, const ParticipantPrefix& p) const;
  // The role `claim` proves for the participant of prefix `p`; nullopt when it is not a claim,
  // was made under another key, or names another participant.
  std::optional<std::string> verify(const std::string& claim, const ParticipantPrefix& p) const;
  // The DDS partition of the run's publishers and subscribers, "gustguard-run-" and 16 hex
  // digits of SipHash under the key: the same for every service of the run, public (it travels
  // in discovery), and telling nothing of the key. A writer outside it never matches the run's
  // readers, so a stranger's samples are never sent to them (docs/security.md, "A stranger's
  // flood").
  std::string partition() const;

 private:
  explicit RunKey(const std::array<std::uint8_t, 16>& k) : k_(k) {}
  std::uint64_t tag(const std::string& role, const ParticipantPrefix& p) const;
  std::array<std::uint8_t, 16> k_;
};

}  // namespace gustguard::scheme
