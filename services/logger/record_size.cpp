#include "record_size.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gustguard/dds/io/fields.hpp"
#include "gustguard/scheme/tick_order.hpp"
#include "gustguard/scheme/tick_record.hpp"
#include "gustguard_topics.h"
#include "sqlite_store.hpp"

namespace gustguard::logger {

namespace {

// zstd -3 on log.db: 2.1 x smaller (452 MB -> 214 MB, a 20 min headline run, 16 KiB pages;
// docs/benchmarks.md, "Soak").
constexpr double kZstdRatio = 2.1;
// trajectory.csv: %.17g values and the time to the microsecond, 16.2 bytes a value with its
// comma on average (64.3 MB for 180 001 rows of 22 columns, a 180 s headline run).
constexpr double kCsvBytesPerValue = 16.5;

// A sample as a run fills it: every floating-point field a fraction (8 bytes on disk), counters
// and stamps of their usual magnitude, the plan's arrays only as far as its horizon (the rest are
// zeros, which SQLite stores in no bytes).
template <class Msg>
Msg representative(int horizon) {
  Msg m;
  int i = 0;
  dds::fields::visit_mut(m, [&](const std::string& name, auto& field) {
    using T = std::remove_reference_t<decltype(field)>;
    ++i;
    if constexpr (std::is_floating_point_v<T>) {
      // Arrays: name_<step> or x_<step>_<state>; a step past the horizon (x: past N) is zero.
      const auto us = name.find('_');
      int step = -1;
      if (name.rfind("x_", 0) == 0 || name.rfind("u_", 0) == 0 || name.rfind("alpha_lo_", 0) == 0 ||
          name.rfind("alpha_hi_", 0) == 0 || name.rfind("slack_", 0) == 0) {
        const std::string rest =
            name.rfind("alpha_", 0) == 0 ? name.substr(9) : name.substr(us + 1);
        step = std::atoi(rest.c_str());
      }
      const int last = name.rfind("x_", 0) == 0 ? horizon : horizon - 1;
      const bool zero = (step >= 0 && step > last) || name.rfind("slack_", 0) == 0;
      field = zero ? T(0) : static_cast<T>(0.1234567890123 * i);
    } else if constexpr (std::is_integral_v<T>) {
      if (name == "publish_ns" || name == "plan_publish_ns") {
        field = static_cast<T>(1798142085156003405ULL);
      } else if (name == "seq" || name == "plan_seq") {
        field = static_cast<T>(1800000);
      } else if (name == "tick" || name == "plan_tick") {
        field = static_cast<T>(180000);
      } else if (name == "horizon") {
        field = static_cast<T>(horizon);
      } else {
        field = static_cast<T>(1);
      }
    }
  });
  return m;
}

// [bytes] per row of Msg's table, measured on n rows in an in-memory database like log.db.
template <class Msg>
double bytes_per_row(const Msg& proto, int n = 20000) {
  Db db(":memory:", true);
  Table t(db, "t", proto);
  db.begin();
  for (int i = 0; i < n; ++i) t.insert(proto, 1798142085156003405ULL, false);
  db.commit();
  const auto pages = db.row("PRAGMA page_count");
  const auto size = db.row("PRAGMA page_size");
  if (pages.empty() || size.empty()) return 0.0;
  // Less the schema page; the table's interior pages count, as in log.db.
  return static_cast<double>((std::get<std::int64_t>(pages[0]) - 1) *
                             std::get<std::int64_t>(size[0])) /
         n;
}

}  // namespace

RecordSize record_size(const scenario::Scenario& s, int workers) {
  const scheme::TickOrder order(s);
  RecordSize r;
  r.duration_s = s.duration_s;
  const double samples_per_s = 1.0 / s.dt_s;
  const double ticks_per_s = samples_per_s / static_cast<double>(order.samples_per_tick());
  const bool closed = s.closed_loop();
  const double plans_per_s =
      closed ? ticks_per_s / order.plan_period_ticks() * std::max(1, workers) : 0.0;
  const int n = std::max(1, s.controller.nmpc.horizon_steps);
  auto add = [&](const char* table, double bytes, double per_s) {
    r.tables[table] = {{"bytes_per_row", bytes}, {"rows_per_s", per_s}};
    r.db_bytes_per_s += bytes * per_s;
  };
  add("state", bytes_per_row(representative<msg::State>(n)), samples_per_s);
  add("truth", bytes_per_row(representative<msg::Truth>(n)), samples_per_s);
  if (closed) {
    add("plan", bytes_per_row(representative<msg::Plan>(n)), plans_per_s);
    add("command", bytes_per_row(representative<msg::Command>(n)), ticks_per_s);
    add("residue", bytes_per_row(representative<msg::Residue>(n)), ticks_per_s);
    add("bound", bytes_per_row(representative<msg::Bound>(n)), ticks_per_s);
    if (s.uses_estimate()) {
      add("estimate", bytes_per_row(representative<msg::Estimate>(n)),
          ticks_per_s / order.plan_period_ticks());
    }
  }
  // Each service's status, about once a second (a few hundred bytes: negligible, but counted).
  add("status", 200.0, closed ? 4.0 + (workers > 1 ? 1.0 : 0.0) : 1.0);
  const double columns = 8.0 + (closed ? static_cast<double>(scheme::tick_columns().size()) : 0.0);
  r.csv_bytes_per_s = samples_per_s * (columns * kCsvBytesPerValue);
  return r;
}

int check_record_size(const scenario::Scenario& s, int workers, const std::string& dir,
                      bool compressed, bool with_csv) {
  const RecordSize r = record_size(s, workers);
  spdlog::debug("record: bytes per row and rows per second by table: {}", r.tables.dump());
  const double gb = 1e9;
  if (s.open_ended) {
    // No length to check: how long the free space lasts, and a warning below a day.
    std::filesystem::path p = dir.empty() ? std::filesystem::path(".") : std::filesystem::path(dir);
    while (!p.empty() && !std::filesystem::exists(p)) p = p.parent_path();
    if (p.empty()) p = ".";
    const double free_b = static_cast<double>(std::filesystem::space(p).available);
    const double hours = free_b / (r.db_bytes_per_s * 3600);
    std::printf(
        "record: log.db %.2f GB per hour (%.1f MB per minute)%s; this run: until stopped; the "
        "%.1f GB free on %s hold %.1f hours of it\n",
        r.db_bytes_per_s * 3600 / gb, r.db_bytes_per_s * 60 / 1e6,
        compressed ? ", compressed to log.db.zst after the run" : "", free_b / gb,
        p.string().c_str(), hours);
    std::fflush(stdout);
    return hours < 24.0 ? 1 : 0;
  }
  // While the run lasts log.db grows uncompressed; the csv is written after it.
  const double db = r.db_bytes_per_s * r.duration_s;
  const double csv = with_csv ? r.csv_bytes_per_s * r.duration_s : 0.0;
  const double need = db + csv;
  const double kept = (compressed ? db / kZstdRatio : db) + csv;
  std::filesystem::path p = dir.empty() ? std::filesystem::path(".") : std::filesystem::path(dir);
  while (!p.empty() && !std::filesystem::exists(p)) p = p.parent_path();
  if (p.empty()) p = ".";
  const auto space = std::filesystem::space(p);
  const double free_b = static_cast<double>(space.available);
  std::printf(
      "record: log.db %.2f GB per hour (%.1f MB per minute)%s; trajectory.csv %.2f GB per hour%s;"
      " this run (%.0f s): %.0f MB while it runs, %.0f MB kept; free on %s: %.1f GB\n",
      r.db_bytes_per_s * 3600 / gb, r.db_bytes_per_s * 60 / 1e6,
      compressed ? ", compressed to log.db.zst after the run" : "", r.csv_bytes_per_s * 3600 / gb,
      with_csv ? "" : " (not written: --rebuild writes it)", r.duration_s, need / 1e6, kept / 1e6,
      p.string().c_str(), free_b / gb);
  std::fflush(stdout);
  if (need > free_b) return 5;
  if (free_b - need < std::max(2.0 * gb, 0.1 * static_cast<double>(space.capacity))) return 1;
  return 0;
}

}  // namespace gustguard::logger
