#pragma once
// The size a run's record will have, from the scenario, before it starts: each table's bytes per
// row measured by writing representative rows into an in-memory database laid out as log.db is
// (same page size, same columns), times the rate the scenario gives the table. launch.sh asks
// for it (gustguard-logger --record-size) and checks it against the free space of --out.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "gustguard/scenario/scenario.hpp"

namespace gustguard::logger {

struct RecordSize {
  double db_bytes_per_s = 0.0;   // log.db
  double csv_bytes_per_s = 0.0;  // trajectory.csv
  double duration_s = 0.0;       // [s] the scenario's
  nlohmann::json tables;         // {table: {bytes_per_row, rows_per_s}}
};

// A run longer than this has no trajectory.csv (log.db is the record: --rebuild writes the file)
// and its log.db is compressed, unless asked otherwise (decision 0021) [s].
inline constexpr double kLongRunS = 600.0;

// "yes", "no", or "auto": yes for a run of at most kLongRunS (long_is_yes: longer).
inline bool decide(const std::string& v, const scenario::Scenario& s, bool long_is_yes = false) {
  if (v == "auto") return (s.duration_s > kLongRunS) == long_is_yes;
  return v == "yes";
}

// workers: NMPC workers of the run (a standby doubles the plans).
RecordSize record_size(const scenario::Scenario& s, int workers);

// One line for people: per hour and for this run, and the free space of dir's filesystem; the
// verdict as an exit code: 0 it fits, 1 it fits with less than a tenth of the disk or 2 GB to
// spare (warn), 5 it cannot fit.
int check_record_size(const scenario::Scenario& s, int workers, const std::string& dir,
                      bool compressed, bool with_csv);

}  // namespace gustguard::logger
