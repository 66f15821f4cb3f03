#include "logger_service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "gustguard/sim/run.hpp"

namespace gustguard {

using dds::ServiceState;

namespace {

std::string db_path_of(const LoggerService::Options& lo) {
  return lo.db_path.empty() ? lo.out_dir + "/log.db" : lo.db_path;
}

std::unique_ptr<logger::Db> open_fresh(const LoggerService::Options& lo) {
  std::filesystem::create_directories(lo.out_dir);
  const std::string p = db_path_of(lo);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
  return std::make_unique<logger::Db>(p, true);
}

sim::TruthSample to_truth(const msg::Truth& m) {
  sim::TruthSample t;
  t.seq = m.hdr().seq();
  t.t = m.hdr().sim_time_s();
  for (int i = 0; i < model::kNx; ++i) t.x[i] = m.x()[i];
  t.gust_mps = m.gust_mps();
  t.beta_c = m.beta_c();
  t.command_age_ms = m.command_age_ms();
  t.command_source = m.command_source();
  return t;
}

}  // namespace

LoggerService::LoggerService(const dds::ServiceOptions& opt, const Options& lo)
    : opt_(opt),
      s_(opt.scenario),
      lo_(lo),
      db_(open_fresh(lo)),
      node_("logger", opt.domain, opt.clock),
      state_r_(node_.participant(), dds::topic::kState, dds::kLoggerProfile),
      truth_r_(node_.participant(), dds::topic::kTruth, dds::kLoggerProfile),
      plan_r_(node_.participant(), dds::topic::kPlan, dds::kLoggerProfile),
      cmd_r_(node_.participant(), dds::topic::kCommand, dds::kLoggerProfile),
      residue_r_(node_.participant(), dds::topic::kResidue, dds::kLoggerProfile),
      bound_r_(node_.participant(), dds::topic::kBound, dds::kLoggerProfile),
      status_w_(dds::make_status_writer<msg::LoggerStatus, msg::LoggerStatusPubSubType>(node_)),
      log_(opt.scenario) {
  if (lo_.expect.empty()) {
    lo_.expect = {"plant"};
    if (s_.closed_loop()) lo_.expect.insert(lo_.expect.end(), {"indi", "nmpc", "bound"});
  }
  board_ = std::make_unique<dds::StatusBoard>(
      node_.participant(), std::vector<std::string>{"plant", "indi", "nmpc", "bound"});
  auto add = [&](const std::string& name, const auto& proto) {
    tables_[name] = std::make_unique<logger::Table>(*db_, name, proto);
  };
  add("state", msg::State{});
  add("truth", msg::Truth{});
  add("plan", msg::Plan{});
  add("command", msg::Command{});
  add("residue", msg::Residue{});
  add("bound", msg::Bound{});
  add("status_plant", msg::PlantStatus{});
  add("status_indi", msg::IndiStatus{});
  add("status_nmpc", msg::NmpcStatus{});
  add("status_bound", msg::BoundStatus{});
  for (auto* c : {&state_r_.condition(), &truth_r_.condition(), &plan_r_.condition(),
                  &cmd_r_.condition(), &residue_r_.condition(), &bound_r_.condition()}) {
    node_.attach(*c);
  }
  board_->attach(node_);
  node_.set_status_publisher([this] { publish_status(); });
  dds::set_stop_handler([this] { node_.request_stop(); });
  spdlog::info("recording domain {} into {}", opt.domain, db_path_of(lo_));
}

LoggerService::~LoggerService() = default;

void LoggerService::publish_status() {
  msg::LoggerStatus st;
  auto& h = node_.health();
  h.samples_in = state_r_.taken() + truth_r_.taken() + plan_r_.taken() + cmd_r_.taken() +
                 residue_r_.taken() + bound_r_.taken();
  h.rejected = rejections_.count() + board_->rejected();
  h.last_seq = log_.newest_seq();
  node_.fill(st.health());
  std::uint64_t rows = 0;
  for (const auto& [_, t] : tables_) rows += t->rows();
  st.rows(rows);
  const long have = static_cast<long>(log_.states());
  st.seq_gaps(static_cast<std::uint64_t>(std::max(0L, log_.newest_seq() + 1 - have)));
  st.pending_rows(0);
  status_w_.write(st);
}

template <class Msg, class R, class Keep>
void LoggerService::drain_topic(R& reader, logger::Table& table, Keep keep) {
  Msg m;
  std::uint64_t rx = 0;
  while (reader.take(m, &rx)) {
    const bool ok =
        rejections_.accept(reader.topic_name(), m.hdr().seq(), dds::check(m, envelope_));
    table.insert(m, rx, !ok);
    if (ok) keep(m);
  }
}

void LoggerService::drain() {
  db_->begin();
  drain_topic<msg::State>(state_r_, *tables_["state"], [&](const msg::State& m) {
    log_.add_state(m.hdr().seq(), m.hdr().publish_ns());
  });
  drain_topic<msg::Truth>(truth_r_, *tables_["truth"],
                          [&](const msg::Truth& m) { log_.add_truth(to_truth(m)); });
  drain_topic<msg::Plan>(plan_r_, *tables_["plan"], [&](const msg::Plan& m) {
    log_.add_plan(dds::to_plan(m), m.hdr().publish_ns());
  });
  drain_topic<msg::Command>(cmd_r_, *tables_["command"], [&](const msg::Command& m) {
    log_.add_command(dds::to_command(m), m.hdr().publish_ns(), m.plan_publish_ns());
  });
  drain_topic<msg::Residue>(residue_r_, *tables_["residue"],
                            [&](const msg::Residue& m) { log_.add_residue(dds::to_residue(m)); });
  drain_topic<msg::Bound>(bound_r_, *tables_["bound"],
                          [&](const msg::Bound& m) { log_.add_bound(dds::to_bound(m)); });
  board_->poll([&](const std::string& svc, const msg::ServiceHealth&,
                   const std::function<void(const dds::StatusBoard::FieldSink&)>& visit) {
    std::vector<logger::Value> values;
    nlohmann::json& last = last_status_[svc];
    visit([&](const std::string& name, const dds::StatusBoard::FieldValue& v) {
      values.push_back(v);
      std::visit([&](const auto& x) { last[name] = x; }, v);
    });
    tables_["status_" + svc]->insert_values(values, dds::wall_ns());
  });
  db_->commit();
}

bool LoggerService::run_complete() const {
  // Every expected producer has flushed its outputs (its writers were acknowledged by us before
  // it said "finished"), so nothing more is coming.
  for (const auto& p : lo_.expect) {
    if (!board_->at_least(p, ServiceState::kFinished)) return false;
  }
  return true;
}

int LoggerService::run() {
  const std::string start = sim::now_iso8601();
  node_.set_state(ServiceState::kReady);
  auto plant_done = std::chrono::steady_clock::time_point::max();
  bool running = false;
  while (node_.wait(std::chrono::milliseconds(100))) {
    drain();
    // Batches: the readers keep everything (keep-all), so the logger need not wake for every
    // sample; waking 50 times a second leaves the CPU to the control loop.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!running && board_->at_least("plant", ServiceState::kRunning)) {
      running = true;
      node_.set_state(ServiceState::kRunning);
    }
    if (run_complete()) break;
    const auto plant = board_->latest("plant");
    if (plant && (plant->service_state() == static_cast<uint16_t>(ServiceState::kFinished) ||
                  plant->service_state() == static_cast<uint16_t>(ServiceState::kFailed))) {
      const auto now = std::chrono::steady_clock::now();
      if (plant_done == std::chrono::steady_clock::time_point::max()) plant_done = now;
      if (now - plant_done > std::chrono::duration<double>(lo_.end_grace_s)) {
        std::vector<std::string> missing;
        for (const auto& p : lo_.expect) {
          if (!board_->at_least(p, ServiceState::kFinished)) missing.push_back(p);
        }
        spdlog::warn("plant finished {} s ago; no final status from [{}]: closing the run",
                     lo_.end_grace_s, fmt::join(missing, ", "));
        break;
      }
    }
  }
  drain();
  write_outputs(start);
  node_.set_state(ServiceState::kFinished);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

namespace {
// Samples that could not be decoded, by topic: {"state": n, ...}.
nlohmann::json undecodable(const dds::Participant& p) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < dds::kTopicKinds; ++k) {
    const auto kind = static_cast<dds::TopicKind>(k);
    j[dds::to_string(kind)] = p.undecodable(kind);
  }
  return j;
}
nlohmann::json undecodable(const msg::ServiceHealth& h) {
  return {{"state", h.undecodable_state()},     {"truth", h.undecodable_truth()},
          {"plan", h.undecodable_plan()},       {"command", h.undecodable_command()},
          {"residue", h.undecodable_residue()}, {"bound", h.undecodable_bound()},
          {"status", h.undecodable_status()}};
}
}  // namespace

void LoggerService::write_outputs(const std::string& start_iso) {
  const std::string dir = lo_.out_dir;
  // The trajectory and figures exactly as the in-process runner writes them.
  const sim::Trajectory tr = log_.trajectory();
  sim::write_trajectory_csv(tr, dir + "/trajectory.csv");
  nlohmann::json summary = log_.summary(tr);
  nlohmann::json dist = log_.completeness();
  dist["clock"] = dds::to_string(opt_.clock);
  dist["rejected"] = rejections_.count();
  dist["rejected_statuses"] = board_->rejected();
  dist["undecodable"] = undecodable(node_.participant());
  if (log_.states() >= 2) dist["run_wall_s"] = log_.run_wall_s();
  // Counters from each service's last status.
  nlohmann::json services = nlohmann::json::object();
  for (const std::string svc : {"plant", "indi", "nmpc", "bound"}) {
    if (const auto h = board_->latest(svc)) {
      std::string host(h->host().data(), h->host().size());
      host = host.substr(0, host.find('\0'));
      services[svc] = {{"host", host},
                       {"pid", h->pid()},
                       {"state", dds::to_string(static_cast<ServiceState>(h->service_state()))},
                       {"samples_in", h->samples_in()},
                       {"samples_out", h->samples_out()},
                       {"rejected", h->rejected()},
                       {"deadline_misses", h->deadline_misses()},
                       {"fallbacks", h->fallbacks()},
                       {"undecodable", undecodable(*h)},
                       {"status", last_status_[svc]}};
    }
  }
  dist["services"] = services;
  summary["distributed"] = dist;
  summary["latency_ms"] = log_.latency_ms();
  sim::write_json(summary, dir + "/summary.json");

  nlohmann::json manifest = sim::manifest_json(s_, dist.value("run_wall_s", 0.0), start_iso);
  manifest["runner"] = std::string("gustguard distributed (") + dds::to_string(opt_.clock) + ")";
  manifest["domain"] = opt_.domain;
  manifest["services"] = services;
  sim::write_json(manifest, dir + "/manifest.json");
  spdlog::info(
      "wrote {}: {} states ({} missing), {} plans, {} commands; trajectory.csv, summary.json, "
      "manifest.json",
      dir, log_.states(), dist["missing_state_seqs"].get<long>(),
      dist["samples"]["plan"].get<std::size_t>(), dist["samples"]["command"].get<std::size_t>());
}

}  // namespace gustguard
