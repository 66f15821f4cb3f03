#pragma once
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gustguard/dds/node.hpp"
#include "gustguard/dds/service_main.hpp"
#include "gustguard/dds/status_board.hpp"

struct sqlite3;

namespace gustguard {

class Db;
class Table;

class LoggerService {
 public:
  struct Options {
    std::string out_dir;
    std::string db_path;
    double end_grace_s = 5.0;
    std::vector<std::string> expect;  // default: plant, and indi, nmpc, bound in closed loop
  };
  LoggerService(const dds::ServiceOptions& opt, const Options& lo);
  ~LoggerService();
  int run();
  static int export_csv(const std::string& db_path, const std::string& dir);

 private:
  void drain();
  bool run_complete() const;
  void write_outputs(const std::string& start_iso);
  void publish_status();
  std::vector<double> tick_values(long tick) const;
  void summarize_scheme(nlohmann::json* summary) const;
  static const std::vector<std::string> kStagedColumns;

  const dds::ServiceOptions& opt_;
  const scenario::Scenario& s_;
  Options lo_;
  long n_;
  long ticks_per_period_;
  std::unique_ptr<Db> db_;
  dds::Node node_;
  dds::StateReader state_r_;
  dds::TruthReader truth_r_;
  dds::PlanReader plan_r_;
  dds::CommandReader cmd_r_;
  dds::ResidueReader residue_r_;
  dds::BoundReader bound_r_;
  dds::StatusWriter<msg::LoggerStatus, msg::LoggerStatusPubSubType> status_w_;
  std::unique_ptr<dds::StatusBoard> board_;
  std::map<std::string, std::unique_ptr<Table>> tables_;
  std::uint64_t rejected_ = 0;

  // What the outputs need, by plant sample / tick.
  std::map<long, msg::Truth> truth_;
  std::map<long, std::uint64_t> state_pub_ns_;
  std::map<long, msg::Plan> plans_;  // by tick (only the header and scalar fields are used)
  std::map<long, msg::Command> commands_;
  std::map<long, msg::Residue> residues_;
  std::map<long, msg::Bound> bounds_;
  std::map<std::string, nlohmann::json>
      last_status_;  // every field of each service's newest status
  long state_max_seq_ = -1;
  bool end_seen_ = false;
};

}  // namespace gustguard
