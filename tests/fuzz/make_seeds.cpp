// Writes the seed corpus of the sample fuzz targets from a run's log.db: for each topic type a few
// samples of the run (its first, one in the middle, its last), serialized as a writer sends them,
// and for types with booleans one with a boolean byte of 2; for the status target one sample of
// each status type, prefixed by its selector byte (fuzz_status.cpp).
//   gustguard-fuzz-seeds RUN/log.db tests/fuzz/corpus
#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gustguard/dds/io/fields.hpp"
#include "gustguard/dds/testing/raw_writer.hpp"
#include "gustguard_topicsPubSubTypes.h"

namespace fields = gustguard::dds::fields;
namespace msg = gustguard::msg;
namespace fs = std::filesystem;

namespace {

// Row `rowid` of `table`, read back into a sample column by column.
template <class Msg>
bool read_row(sqlite3* db, const std::string& table, long long rowid, Msg* m) {
  sqlite3_stmt* st = nullptr;
  const std::string sql = "SELECT * FROM \"" + table + "\" WHERE rowid = " + std::to_string(rowid);
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) return false;
  bool ok = sqlite3_step(st) == SQLITE_ROW;
  int c = 0;
  if (ok) {
    fields::visit_mut(*m, [&](const std::string&, auto& field) {
      switch (sqlite3_column_type(st, c)) {
        case SQLITE_INTEGER:
          fields::assign(field, fields::Value(std::int64_t{sqlite3_column_int64(st, c)}));
          break;
        case SQLITE_FLOAT:
          fields::assign(field, fields::Value(sqlite3_column_double(st, c)));
          break;
        case SQLITE_TEXT:
          fields::assign(field, fields::Value(std::string(
                                    reinterpret_cast<const char*>(sqlite3_column_text(st, c)))));
          break;
        default:
          break;
      }
      ++c;
    });
  }
  sqlite3_finalize(st);
  return ok;
}

long long rows(sqlite3* db, const std::string& table) {
  sqlite3_stmt* st = nullptr;
  const std::string sql = "SELECT max(rowid) FROM \"" + table + "\"";
  long long n = 0;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return n;
}

void write(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  std::printf("%s (%zu bytes)\n", p.c_str(), bytes.size());
}

template <class Msg, class PubSub>
void seeds(sqlite3* db, const std::string& table, const fs::path& dir, bool has_bool) {
  const long long n = rows(db, table);
  for (long long r : {1LL, n / 2, n}) {
    Msg m;
    if (r < 1 || !read_row(db, table, r, &m)) continue;
    const auto bytes = gustguard::dds::serialized<PubSub>(m);
    write(dir / (table + "_" + std::to_string(r)), bytes);
    if (has_bool && r == n / 2) {
      auto bad = bytes;
      bad.back() = 2;
      write(dir / (table + "_" + std::to_string(r) + "_bool2"), bad);
    }
  }
}

template <class Msg, class PubSub>
void status_seed(sqlite3* db, const std::string& table, std::uint8_t selector,
                 const fs::path& dir) {
  Msg m;
  if (!read_row(db, table, rows(db, table), &m)) return;
  std::vector<std::uint8_t> bytes = {selector};
  const auto s = gustguard::dds::serialized<PubSub>(m);
  bytes.insert(bytes.end(), s.begin(), s.end());
  write(dir / table, bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s RUN/log.db CORPUS_DIR\n", argv[0]);
    return 2;
  }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(argv[1], &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::fprintf(stderr, "cannot open %s\n", argv[1]);
    return 2;
  }
  const fs::path out = argv[2];
  seeds<msg::State, msg::StatePubSubType>(db, "state", out / "state", false);
  seeds<msg::Truth, msg::TruthPubSubType>(db, "truth", out / "truth", false);
  seeds<msg::Plan, msg::PlanPubSubType>(db, "plan", out / "plan", false);
  seeds<msg::Command, msg::CommandPubSubType>(db, "command", out / "command", true);
  seeds<msg::Residue, msg::ResiduePubSubType>(db, "residue", out / "residue", true);
  seeds<msg::Bound, msg::BoundPubSubType>(db, "bound", out / "bound", false);
  seeds<msg::Estimate, msg::EstimatePubSubType>(db, "estimate", out / "estimate", true);
  seeds<msg::GustReport, msg::GustReportPubSubType>(db, "gust_report", out / "gust_report", false);
  status_seed<msg::PlantStatus, msg::PlantStatusPubSubType>(db, "status_plant", 0, out / "status");
  status_seed<msg::IndiStatus, msg::IndiStatusPubSubType>(db, "status_indi", 1, out / "status");
  status_seed<msg::NmpcStatus, msg::NmpcStatusPubSubType>(db, "status_nmpc", 2, out / "status");
  status_seed<msg::BoundStatus, msg::BoundStatusPubSubType>(db, "status_bound", 3, out / "status");
  status_seed<msg::GustSensorStatus, msg::GustSensorStatusPubSubType>(db, "status_gustsensor", 4,
                                                                      out / "status");
  sqlite3_close(db);
  return 0;
}
