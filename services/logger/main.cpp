// gustguard-logger: records every topic of a run into one SQLite database (WAL), then writes the
// run's trajectory.csv and summary.json in the in-process runner's format, read back from the
// database. With --export DIR it turns a database into one CSV file per table instead; with
// --rebuild DIR it writes DIR/trajectory.csv from DIR/log.db (a run recorded with
// --trajectory no).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>

#include "db_source.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "logger_service.hpp"
#include "record_size.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-logger: records a run into SQLite"};
  gustguard::dds::ServiceOptions opt;
  gustguard::LoggerService::Options lo;
  std::string export_dir, rebuild_dir, trajectory = "auto", compress = "auto";
  bool record_size = false;
  app.add_option("--out", lo.out_dir,
                 "run directory: log.db, trajectory.csv, summary.json, manifest.json");
  app.add_option("--db", lo.db_path, "database file (default: OUT/log.db)");
  app.add_option("--export", export_dir,
                 "write every table of --db (or DIR/log.db) as DIR/<table>.csv and exit");
  app.add_option(
      "--end-grace", lo.end_grace_s,
      "[s] after the plant finished, wait this long for the other services' last samples");
  app.add_flag("--append", lo.append,
               "continue the run in OUT/log.db (a restarted logger): the outputs cover the whole "
               "run and state the time the logger was down");
  app.add_option("--expect", lo.expect, "producers whose finished status ends the run")
      ->delimiter(',');
  app.add_option("--trajectory", trajectory,
                 "yes: write OUT/trajectory.csv at the end of the run; no: log.db is the record "
                 "(--rebuild writes the file later); auto (default): yes for a run of at most "
                 "600 s")
      ->check(CLI::IsMember({"yes", "no", "auto"}));
  app.add_flag("--record-size", record_size,
               "print the record's size for --scenario (per hour and for the run) against the free "
               "space of --out's filesystem and exit: 0 it fits, 1 it fits with little to spare, "
               "5 it does not fit");
  app.add_option("--compress", compress,
                 "with --record-size: log.db is compressed to log.db.zst after the run (launch.sh "
                 "does it): yes, no, auto (yes for a run longer than 600 s)")
      ->check(CLI::IsMember({"yes", "no", "auto"}));
  app.add_option("--rebuild", rebuild_dir,
                 "write DIR/trajectory.csv from DIR/log.db (or --db) for --scenario and exit");
  // --export needs no scenario and no DDS.
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--export" || std::string(argv[i]).rfind("--export=", 0) == 0) {
      return gustguard::dds::service_main(
          "logger", argc, argv, app, opt,
          [&](auto&) {
            return gustguard::logger::export_csv(
                lo.db_path.empty() ? export_dir + "/log.db" : lo.db_path, export_dir);
          },
          false);
    }
  }
  // --record-size and --rebuild need the scenario, no DDS.
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--record-size") {
      return gustguard::dds::service_main("logger", argc, argv, app, opt, [&](auto& o) {
        const bool csv = gustguard::logger::decide(trajectory, o.scenario);
        const bool zstd = gustguard::logger::decide(compress, o.scenario, true);
        const int v =
            gustguard::logger::check_record_size(o.scenario, o.workers, lo.out_dir, zstd, csv);
        // For launch.sh: what it is to do.
        if (o.scenario.open_ended && o.clock == gustguard::dds::Clock::kLockstep) {
          spdlog::error("{}: duration_s: until_stopped needs --clock realtime", o.scenario.file);
          return 2;
        }
        std::printf("trajectory=%s compress=%s duration_s=%.17g until_stopped=%s\n",
                    csv ? "yes" : "no", zstd ? "yes" : "no", o.scenario.duration_s,
                    o.scenario.open_ended ? "yes" : "no");
        if (v == 5) spdlog::error("the run's record does not fit on the disk of {}", lo.out_dir);
        if (v == 1) spdlog::warn("the run's record leaves little free space on {}", lo.out_dir);
        return v;
      });
    }
  }
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--rebuild" || std::string(argv[i]).rfind("--rebuild=", 0) == 0) {
      return gustguard::dds::service_main("logger", argc, argv, app, opt, [&](auto& o) {
        const std::string db = lo.db_path.empty() ? rebuild_dir + "/log.db" : lo.db_path;
        if (!std::filesystem::exists(db)) {
          spdlog::error("--rebuild: no database {}", db);
          return 2;
        }
        gustguard::logger::Db d(db, false);
        const auto out = gustguard::rebuild(d, gustguard::logger::as_recorded(d, o.scenario),
                                            rebuild_dir + "/trajectory.csv");
        spdlog::info("wrote {}/trajectory.csv: {} rows", rebuild_dir, out.rows);
        return 0;
      });
    }
  }
  return gustguard::dds::service_main("logger", argc, argv, app, opt, [&](auto& o) {
    if (lo.out_dir.empty()) throw std::invalid_argument("--out DIR is required");
    lo.trajectory = gustguard::logger::decide(trajectory, o.scenario);
    gustguard::LoggerService svc(o, lo);
    return gustguard::dds::run_service(svc);
  });
}
