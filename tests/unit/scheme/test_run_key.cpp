// The run key (docs/security.md, "The run key"): SipHash-2-4 against its published test vectors,
// claims that verify only for their own participant and key, keys that are refused when
// malformed, and a gate that admits only proven writers of its roles whoever writes first.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <optional>
#include <string>
#include <vector>

#include "gustguard/scheme/run_key.hpp"
#include "gustguard/scheme/sample_gate.hpp"

using namespace gustguard::scheme;

namespace {
ParticipantPrefix prefix(std::uint8_t n) {
  ParticipantPrefix p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(0x10 + i);
  p[11] = n;
  return p;
}
WriterId writer_of(const ParticipantPrefix& p, std::uint8_t entity) {
  WriterId w{};
  std::copy(p.begin(), p.end(), w.begin());
  w[15] = entity;
  return w;
}
}  // namespace

// The reference vectors of the SipHash paper (appendix A; vectors.h of the reference code):
// key 00..0f, messages 00..(n-1).
TEST(RunKey, SipHashMatchesTheReferenceVectors) {
  std::array<std::uint8_t, 16> k{};
  std::uint8_t m[64];
  for (int i = 0; i < 16; ++i) k[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  for (int i = 0; i < 64; ++i) m[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(siphash24(k, m, 0), 0x726fdb47dd0e0e31ULL);
  EXPECT_EQ(siphash24(k, m, 15), 0xa129ca6149be45e5ULL);
}

TEST(RunKey, AClaimProvesItsRoleOnlyForItsParticipantAndKey) {
  const RunKey key = RunKey::parse("000102030405060708090a0b0c0d0e0f", "test");
  const RunKey other = RunKey::parse("f00102030405060708090a0b0c0d0e0f", "test");
  const std::string c = key.claim("indi", prefix(1));
  EXPECT_EQ(c.rfind("gg-run-key-1 indi ", 0), 0u) << c;
  EXPECT_EQ(key.verify(c, prefix(1)), std::optional<std::string>("indi"));
  EXPECT_EQ(key.verify(c, prefix(2)), std::nullopt) << "a claim copied by another participant";
  EXPECT_EQ(other.verify(c, prefix(1)), std::nullopt) << "a claim made under another key";
  std::string renamed = c;
  renamed.replace(13, 4, "nmpc");
  EXPECT_EQ(key.verify(renamed, prefix(1)), std::nullopt) << "a role changed in the claim";
  std::string flipped = c;
  flipped.back() = flipped.back() == '0' ? '1' : '0';
  EXPECT_EQ(key.verify(flipped, prefix(1)), std::nullopt);
  for (const std::string& junk :
       std::vector<std::string>{"", "gg-run-key-1 ", "gg-run-key-1 indi", "indi 0123456789abcdef",
                                std::string("gg-run-key-1 in\0di 0123456789abcdef", 35)})
    EXPECT_EQ(key.verify(junk, prefix(1)), std::nullopt) << junk;
}

TEST(RunKey, ThePartitionIsTheRunsOwnAndTellsNothingOfTheKey) {
  const std::string hex = "000102030405060708090a0b0c0d0e0f";
  const RunKey key = RunKey::parse(hex, "test");
  const RunKey same = RunKey::parse("000102030405060708090A0B0C0D0E0F", "test");
  const RunKey other = RunKey::parse("f00102030405060708090a0b0c0d0e0f", "test");
  const std::string p = key.partition();
  EXPECT_EQ(p.rfind("gustguard-run-", 0), 0u) << p;
  EXPECT_EQ(p.size(), std::string("gustguard-run-").size() + 16) << p;
  EXPECT_EQ(p, same.partition()) << "every service of a run computes the same";
  EXPECT_NE(p, other.partition()) << "another run's is another";
  EXPECT_EQ(p.find(hex.substr(0, 8)), std::string::npos) << "the key shows through: " << p;
  // No DDS partition wildcard: it matches only itself.
  EXPECT_EQ(p.find_first_of("*?[]\\"), std::string::npos) << p;
}

TEST(RunKey, AMalformedKeyIsRefusedNamingWhereItCameFrom) {
  for (const char* bad :
       {"", "0011", "000102030405060708090a0b0c0d0e0f00", "000102030405060708090a0b0c0d0e0g"}) {
    try {
      RunKey::parse(bad, "GUSTGUARD_RUN_KEY");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("GUSTGUARD_RUN_KEY: expected a run key of 32 hex"),
                std::string::npos)
          << e.what();
    }
  }
  setenv("GUSTGUARD_RUN_KEY", "", 1);
  EXPECT_FALSE(RunKey::from_env().has_value());
  setenv("GUSTGUARD_RUN_KEY", "xyz", 1);
  EXPECT_THROW(RunKey::from_env(), std::invalid_argument);
  const std::string fresh = RunKey::random_hex();
  setenv("GUSTGUARD_RUN_KEY", fresh.c_str(), 1);
  EXPECT_TRUE(RunKey::from_env().has_value());
  EXPECT_NE(fresh, RunKey::random_hex());
  unsetenv("GUSTGUARD_RUN_KEY");
}

// The attack the first-come rule loses: a stranger writes before the service does. With the key
// only the proven writer acts; a restarted service's proven writer takes the place at once.
TEST(RunKey, TheGateAdmitsOnlyProvenWritersOfItsRolesWhoeverWritesFirst) {
  const RunKey key = RunKey::parse("000102030405060708090a0b0c0d0e0f", "test");
  const ParticipantPrefix indi = prefix(1), rogue = prefix(9), indi_again = prefix(3);
  // What each participant announced: the rogue copied indi's claim.
  const auto announced = [&](const ParticipantPrefix& p) {
    return p == rogue ? key.claim("indi", indi) : key.claim("indi", p);
  };
  const auto role_of = [&](const WriterId& w) {
    ParticipantPrefix p{};
    std::copy(w.begin(), w.begin() + 12, p.begin());
    return key.verify(announced(p), p);
  };
  WriterGate g(1, 0.3, {"indi"});
  EXPECT_FALSE(g.admits_proven(writer_of(rogue, 2), 0.0, role_of));  // first, but not proven
  EXPECT_TRUE(g.admits_proven(writer_of(indi, 2), 0.01, role_of));
  EXPECT_FALSE(g.admits_proven(writer_of(rogue, 2), 0.02, role_of));
  EXPECT_TRUE(g.admits_proven(writer_of(indi, 2), 0.03, role_of));
  EXPECT_EQ(g.foreign_samples(), 2u);
  // indi restarted: its new participant's writer replaces the old one without waiting.
  EXPECT_TRUE(g.admits_proven(writer_of(indi_again, 2), 0.04, role_of));
  EXPECT_EQ(g.writers_replaced(), 1u);
  EXPECT_EQ(g.admitted(), 1u);
  // A proven participant of another role is foreign to this input.
  WriterGate plans(2, 0.3, {"nmpc", "standby"});
  EXPECT_FALSE(plans.admits_proven(writer_of(indi, 5), 0.0, role_of));
}
