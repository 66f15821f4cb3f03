// dds::Journal (decision 0024): what the loop pushes is what the file gives back, in order, a
// full ring drops and counts instead of waiting, and a file cut short (its writer died) reads up
// to its last whole sample.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "gustguard/dds/io/journal.hpp"
#include "gustguard/dds/run/node.hpp"

namespace ggdds = gustguard::dds;
namespace msg = gustguard::msg;

namespace {

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("gg_journal_") + name + "_" + std::to_string(::getpid())))
      .string();
}

msg::Truth truth(long seq) {
  msg::Truth t;
  ggdds::stamp(t.hdr(), seq, seq / 10, seq * 0.001);
  t.x()[1] = 1e-3 * static_cast<double>(seq);
  t.beta_c(-0.5);
  t.command_source(1);
  return t;
}

using TruthJournal = ggdds::Journal<msg::Truth, msg::TruthPubSubType>;

std::vector<msg::Truth> read_all(const std::string& path, ggdds::JournalRead* r) {
  std::vector<msg::Truth> v;
  *r = ggdds::read_journal<msg::Truth, msg::TruthPubSubType>(
      path, [&](const msg::Truth& m) { v.push_back(m); });
  return v;
}

}  // namespace

TEST(Journal, GivesBackEverySampleInOrder) {
  const std::string p = temp_path("order");
  {
    TruthJournal j(p, 64);
    for (long i = 0; i < 1000; ++i) {
      j.push(truth(i));
      if (i % 50 == 0) usleep(2000);  // the thread drains while the loop goes on
    }
    while (j.written() + j.dropped() < 1000) usleep(1000);
    ASSERT_TRUE(j.close());
    EXPECT_EQ(j.written() + j.dropped(), 1000u);
  }
  ggdds::JournalRead r;
  const auto v = read_all(p, &r);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.samples, r.written);
  EXPECT_EQ(r.samples + r.dropped, 1000u);
  for (size_t i = 1; i < v.size(); ++i) ASSERT_LT(v[i - 1].hdr().seq(), v[i].hdr().seq());
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.back().x()[1], truth(v.back().hdr().seq()).x()[1]);
  EXPECT_EQ(v.back().beta_c(), -0.5);
  std::filesystem::remove(p);
}

TEST(Journal, AFullRingDropsAndCountsWithoutWaiting) {
  const std::string p = temp_path("full");
  TruthJournal j(p, 4);
  // Faster than any thread drains: most of these find the ring full.
  for (long i = 0; i < 100000; ++i) j.push(truth(i));
  ASSERT_TRUE(j.close());
  EXPECT_GT(j.dropped(), 0u);
  EXPECT_EQ(j.written() + j.dropped(), 100000u);
  ggdds::JournalRead r;
  read_all(p, &r);
  EXPECT_EQ(r.dropped, j.dropped());
  EXPECT_EQ(r.samples, j.written());
  std::filesystem::remove(p);
}

TEST(Journal, AFileCutShortReadsToItsLastWholeSample) {
  const std::string p = temp_path("cut");
  {
    TruthJournal j(p, 128);
    for (long i = 0; i < 100; ++i) j.push(truth(i));
    ASSERT_TRUE(j.close());
  }
  const auto size = std::filesystem::file_size(p);
  std::filesystem::resize_file(p, size - 20 - 7);  // no end marker, the last sample cut
  ggdds::JournalRead r;
  const auto v = read_all(p, &r);
  EXPECT_FALSE(r.closed);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(v.size(), 99u);
  std::filesystem::remove(p);
}

TEST(Journal, RefusesAFileOfAnotherType) {
  const std::string p = temp_path("type");
  {
    ggdds::Journal<msg::State, msg::StatePubSubType> j(p, 8);
    ASSERT_TRUE(j.close());
  }
  ggdds::JournalRead r;
  read_all(p, &r);
  EXPECT_NE(r.error.find("expected"), std::string::npos) << r.error;
  EXPECT_EQ(r.samples, 0u);
  std::filesystem::remove(p);
}
