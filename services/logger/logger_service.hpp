#pragma once
// gustguard-logger's service: takes every sample of every topic, stores it (sqlite_store.hpp) and
// keeps it for the end of the run, when the run's outputs are rebuilt from it (sim::RunLog).
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/dds/convert.hpp"
#include "gustguard/dds/envelope.hpp"
#include "gustguard/dds/node.hpp"
#include "gustguard/dds/service_main.hpp"
#include "gustguard/dds/status_board.hpp"
#include "gustguard/sim/run_log.hpp"
#include "sqlite_store.hpp"

namespace gustguard {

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
  };
  LoggerService(const dds::ServiceOptions& opt, const Options& lo);
  ~LoggerService();
  int run();

 private:
  // Takes every sample of one reader: stores it (rejected ones flagged), keeps the valid ones.
  template <class Msg, class R, class Keep>
  void drain_topic(R& reader, logger::Table& table, scheme::WriterGate& writers, Keep keep);
  void drain();
  // A valid sample into the run's log (from DDS, or read back from the database).
  void keep(const msg::State& m);
  void keep(const msg::Truth& m);
  void keep(const msg::Plan& m);
  void keep(const msg::Command& m);
  void keep(const msg::Residue& m);
  void keep(const msg::Bound& m);
  // --append: the rows of the run so far, and this start recorded in logger_starts.
  void read_back();
  nlohmann::json starts_json() const;
  bool run_complete() const;
  void write_outputs(const std::string& start_iso);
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
  dds::StatusWriter<msg::LoggerStatus, msg::LoggerStatusPubSubType> status_w_;
  std::unique_ptr<dds::StatusBoard> board_;
  std::map<std::string, std::unique_ptr<logger::Table>> tables_;
  dds::Rejections rejections_{"logger"};
  // The writers of each topic (applied with a run key only: drain_topic).
  scheme::WriterGate state_writers_{1, 0.3, {"plant"}}, truth_writers_{1, 0.3, {"plant"}},
      plan_writers_{2, 0.3, {"nmpc", "standby"}}, cmd_writers_{1, 0.3, {"indi"}},
      residue_writers_{1, 0.3, {"indi"}}, bound_writers_{1, 0.3, {"bound"}},
      estimate_writers_{1, 0.3, {"indi"}};
  sim::RunLog log_;
  std::map<std::string, nlohmann::json> last_status_;  // every field of each service's newest
};

}  // namespace gustguard
