// gustguard-logger: records every topic of a run into one SQLite database (WAL), then writes the
// run's trajectory.csv and summary.json in the in-process runner's format. With --export DIR it
// turns a database into one CSV file per table instead.
#include "gustguard/dds/service_main.hpp"
#include "logger_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-logger: records a run into SQLite"};
  gustguard::dds::ServiceOptions opt;
  gustguard::LoggerService::Options lo;
  std::string export_dir;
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
  return gustguard::dds::service_main("logger", argc, argv, app, opt, [&](auto& o) {
    if (lo.out_dir.empty()) throw std::invalid_argument("--out DIR is required");
    gustguard::LoggerService svc(o, lo);
    return gustguard::dds::run_service(svc);
  });
}
