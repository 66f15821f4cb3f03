#pragma once
// gustguard-logger's service: takes every sample of every topic and stores it as it comes
// (sqlite_store.hpp); at the end of the run the outputs are rebuilt from the database
// (sim::rebuild_run over db_source.hpp). Nothing of the run is kept in memory but counters, so
// the logger's memory does not grow with the run.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/admission/envelope.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/sim/run_log.hpp"
#include "sqlite_store.hpp"

namespace gustguard {

// The run's outputs rebuilt from its database: trajectory.csv written to csv_path (none when
// empty), the summary's figures, completeness and hop latencies returned.
sim::RunOutputs rebuild(logger::Db& db, const scenario::Scenario& s, const std::string& csv_path);

class LoggerService {
 public:
  struct Options {
    std::string out_dir;
    std::string db_path;
    double end_grace_s = 5.0;
    std::vector<std::string> expect;  // default: plant, and indi, nmpc, bound in closed loop
    // Continue the run recorded in the database (a restarted logger): its rows are read back, the
    // new samples added, and the outputs cover the whole run with the time it was down stated.
    bool append = false;
    // Write trajectory.csv (false: log.db is the record; `gustguard-logger --rebuild DIR` writes
    // it afterwards).
    bool trajectory = true;
    // The realtime services' journals (dds::Journal) merged at the end; empty: OUT/journal.
    std::string journal_dir;
  };
  LoggerService(const dds::ServiceOptions& opt, const Options& lo);
  ~LoggerService();
  int run();

 private:
  // Takes every sample of one reader: stores it (rejected ones flagged), keeps the valid ones.
  template <class Msg, class R, class Keep>
  void drain_topic(R& reader, logger::Table& table, scheme::WriterGate& writers, Keep keep);
  void drain();
  // A valid state: the newest seq and the count the status reports.
  void keep(const msg::State& m);
  // --append: the counters and statuses of the run so far, and this start recorded in
  // logger_starts.
  void read_back();
  nlohmann::json starts_json() const;
  bool run_complete() const;
  // Back to nice 0 once the plant is done (where the process may).
  void end_of_run_priority();
  void write_outputs(const std::string& start_iso);
  // The journals' samples the network did not deliver, into their tables (receipt_ns 0): what
  // each file held and what it filled.
  nlohmann::json import_journals();
  // missing.plans and plans {written, recorded} of the distributed summary, and the record is
  // complete only with every tick's command and residue, and every journalled plan.
  void plans_completeness(const nlohmann::json& journals, const nlohmann::json& services,
                          nlohmann::json* dist);
  // The plant closed its truth journal (its end marker is on disk): the run is over, whatever
  // the network lost of its last samples and of its "finished" status.
  bool plant_journal_closed() const;
  template <class Msg, class PubSub>
  nlohmann::json import_journal(const std::string& path, const std::string& table);
  // Per journalled table, the distinct seqs of the run the network delivered (receipt_ns > 0).
  nlohmann::json delivered();
  void publish_status();

  const dds::ServiceOptions& opt_;
  const scenario::Scenario& s_;
  // What a sample of this run may say (dds::check; docs/architecture.md, "Validation").
  const dds::Envelope envelope_ = dds::envelope_of(s_);
  Options lo_;
  std::unique_ptr<logger::Db> db_;
  dds::Node node_;
  dds::StateReader state_r_;
  dds::TruthReader truth_r_;
  dds::PlanReader plan_r_;
  dds::CommandReader cmd_r_;
  dds::ResidueReader residue_r_;
  dds::BoundReader bound_r_;
  dds::EstimateReader estimate_r_;
  dds::GustReportReader report_r_;  // gustguard-gustsensor's (preview_nmpc)
  dds::StatusWriter<msg::LoggerStatus, msg::LoggerStatusPubSubType> status_w_;
  std::unique_ptr<dds::StatusBoard> board_;
  std::map<std::string, std::unique_ptr<logger::Table>> tables_;
  dds::Rejections rejections_{"logger"};
  // The writers of each topic (applied with a run key only: drain_topic).
  scheme::WriterGate state_writers_{1, 0.3, {"plant"}}, truth_writers_{1, 0.3, {"plant"}},
      plan_writers_{2, 0.3, {"nmpc", "standby"}}, cmd_writers_{1, 0.3, {"indi"}},
      residue_writers_{1, 0.3, {"indi"}}, bound_writers_{1, 0.3, {"bound"}},
      estimate_writers_{1, 0.3, {"indi"}}, report_writers_{1, 0.3, {"gustsensor"}};
  const scheme::TickOrder order_{s_};
  long newest_seq_ = -1;  // newest valid state seq of the run
  long states_kept_ = 0;  // valid state samples of the run (a repeat counts again)
  std::map<std::string, std::uint64_t> foreign_taken_;  // per topic: from foreign participants
  bool end_of_run_seen_ = false;                        // the plant's last truth was taken
  std::map<std::string, nlohmann::json> last_status_;   // every field of each service's newest
};

}  // namespace gustguard
