#include "logger_service.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>
#include <type_traits>

#include "db_source.hpp"
#include "gustguard/dds/io/journal.hpp"
#include "gustguard/scheme/clock_offset_hops.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/sim/run_log.hpp"

namespace gustguard {

using dds::ServiceState;

namespace {

std::string db_path_of(const LoggerService::Options& lo) {
  return lo.db_path.empty() ? lo.out_dir + "/log.db" : lo.db_path;
}

std::unique_ptr<logger::Db> open_db(const LoggerService::Options& lo) {
  std::filesystem::create_directories(lo.out_dir);
  const std::string p = db_path_of(lo);
  if (!lo.append) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
  } else if (!std::filesystem::exists(p)) {
    spdlog::warn("--append: no database {} yet: a new run", p);
  }
  return std::make_unique<logger::Db>(p, true);
}

}  // namespace

LoggerService::LoggerService(const dds::ServiceOptions& opt, const Options& lo)
    : opt_(opt),
      s_(opt.scenario),
      lo_(lo),
      db_(open_db(lo)),
      node_("logger", opt.domain, opt.clock),
      state_r_(node_.participant(), dds::topic::kState, dds::kLoggerProfile),
      truth_r_(node_.participant(), dds::topic::kTruth, dds::kLoggerProfile),
      plan_r_(node_.participant(), dds::topic::kPlan, dds::kLoggerProfile),
      cmd_r_(node_.participant(), dds::topic::kCommand, dds::kLoggerProfile),
      residue_r_(node_.participant(), dds::topic::kResidue, dds::kLoggerProfile),
      bound_r_(node_.participant(), dds::topic::kBound, dds::kLoggerProfile),
      estimate_r_(node_.participant(), dds::topic::kEstimate, dds::kLoggerProfile),
      report_r_(node_.participant(), dds::topic::kGustReport, dds::kLoggerProfile),
      status_w_(dds::make_status_writer<msg::LoggerStatus, msg::LoggerStatusPubSubType>(node_)) {
  if (lo_.expect.empty()) {
    lo_.expect = {"plant"};
    if (s_.closed_loop()) lo_.expect.insert(lo_.expect.end(), {"indi", "nmpc", "bound"});
    if (s_.closed_loop() && opt.workers > 1) lo_.expect.push_back("standby");
    if (s_.closed_loop() && s_.sensors.gust_preview.on) lo_.expect.push_back("gustsensor");
  }
  board_ = std::make_unique<dds::StatusBoard>(
      node_.participant(),
      std::vector<std::string>{"plant", "indi", "nmpc", "bound", "standby", "gustsensor"});
  auto add = [&](const std::string& name, const auto& proto) {
    tables_[name] = std::make_unique<logger::Table>(*db_, name, proto);
  };
  add("state", msg::State{});
  add("truth", msg::Truth{});
  add("plan", msg::Plan{});
  add("command", msg::Command{});
  add("residue", msg::Residue{});
  add("bound", msg::Bound{});
  add("estimate", msg::Estimate{});
  add("gust_report", msg::GustReport{});
  add("status_plant", msg::PlantStatus{});
  add("status_indi", msg::IndiStatus{});
  add("status_nmpc", msg::NmpcStatus{});
  add("status_bound", msg::BoundStatus{});
  add("status_standby", msg::NmpcStatus{});
  add("status_gustsensor", msg::GustSensorStatus{});
  read_back();
  for (auto* c : {&state_r_.condition(), &truth_r_.condition(), &plan_r_.condition(),
                  &cmd_r_.condition(), &residue_r_.condition(), &bound_r_.condition(),
                  &estimate_r_.condition(), &report_r_.condition()}) {
    node_.attach(*c);
  }
  dds::start_node(node_, *board_, [this] { publish_status(); });
  spdlog::info("recording domain {} into {}", opt.domain, db_path_of(lo_));
}

LoggerService::~LoggerService() = default;

void LoggerService::publish_status() {
  msg::LoggerStatus st;
  auto& h = node_.health();
  h.samples_in = state_r_.taken() + truth_r_.taken() + plan_r_.taken() + cmd_r_.taken() +
                 residue_r_.taken() + bound_r_.taken() + estimate_r_.taken() + report_r_.taken();
  h.rejected = rejections_.count() + board_->rejected();
  h.last_seq = newest_seq_;
  node_.fill(st.health());
  std::uint64_t rows = 0;
  for (const auto& [_, t] : tables_) rows += t->rows();
  st.rows(rows);
  st.seq_gaps(static_cast<std::uint64_t>(std::max(0L, newest_seq_ + 1 - states_kept_)));
  st.pending_rows(0);
  status_w_.write(st);
}

template <class Msg, class R, class Keep>
void LoggerService::drain_topic(R& reader, logger::Table& table, scheme::WriterGate& writers,
                                Keep keep) {
  Msg m;
  std::uint64_t rx = 0;
  dds::WriterId from{};
  while (reader.take(m, &rx, &from)) {
    // A participant proven foreign (Participant::is_foreign): counted, not checked or stored, so
    // that its flood costs the logger a take per sample, not a row.
    if (reader.participant().is_foreign(from)) {
      ++foreign_taken_[reader.topic_name()];
      continue;
    }
    std::string why = dds::check(m, envelope_);
    // With a run key a sample from a writer that proved no role of this input is recorded as
    // rejected, like an invalid one: in the table, not in the run. Without one everything valid
    // is kept (the first-come rule would let a stranger's first sample in as well).
    if (why.empty() && reader.participant().keyed() && !dds::admitted(writers, reader, from))
      why = "from a writer that proved no role of this topic with the run key";
    const bool ok = rejections_.accept(reader.topic_name(), m.hdr().seq(), why);
    table.insert(m, rx, !ok);
    if (ok) keep(m);
  }
}

void LoggerService::keep(const msg::State& m) {
  const long seq = m.hdr().seq();
  if (seq < 0 || seq > order_.last_seq()) return;
  newest_seq_ = std::max(newest_seq_, seq);
  ++states_kept_;
}

void LoggerService::read_back() {
  db_->exec(
      "CREATE TABLE IF NOT EXISTS logger_starts (start_ns INTEGER, pid INTEGER, rows_before "
      "INTEGER, last_receipt_ns_before INTEGER)");
  std::uint64_t rows = 0, last_rx = 0;
  if (lo_.append) {
    // The samples stay in the database (the end of the run reads them from there): only the
    // counters the status reports are read back.
    for (const char* table : {"state", "truth", "plan", "command", "residue", "bound"}) {
      const std::vector<logger::Value> v =
          db_->row(std::string("SELECT COUNT(*), MAX(receipt_ns) FROM \"") + table +
                   "\" WHERE sample_rejected = 0");
      if (v.size() == 2 && std::holds_alternative<std::int64_t>(v[0]))
        rows += static_cast<std::uint64_t>(std::get<std::int64_t>(v[0]));
      if (v.size() == 2 && std::holds_alternative<std::int64_t>(v[1]))
        last_rx = std::max(last_rx, static_cast<std::uint64_t>(std::get<std::int64_t>(v[1])));
    }
    const std::vector<logger::Value> st = db_->row(
        "SELECT COUNT(*), MAX(seq) FROM state WHERE sample_rejected = 0 AND seq >= 0 AND seq <= " +
        std::to_string(order_.last_seq()));
    if (st.size() == 2 && std::holds_alternative<std::int64_t>(st[0])) {
      states_kept_ = static_cast<long>(std::get<std::int64_t>(st[0]));
      if (std::holds_alternative<std::int64_t>(st[1]))
        newest_seq_ = static_cast<long>(std::get<std::int64_t>(st[1]));
    }
    // Each service's newest status so far (its counters, should it not report again).
    for (const std::string svc : {"plant", "indi", "nmpc", "bound", "standby", "gustsensor"}) {
      logger::Rows r(*db_, "status_" + svc);
      while (r.next()) {
        nlohmann::json& last = last_status_[svc];
        for (int c = 0; c + 2 < r.columns(); ++c) {
          std::visit([&](const auto& x) { last[r.name(c)] = x; }, r.value(c));
        }
      }
    }
    spdlog::info("--append: {} rows of the run so far, newest state seq {}", rows, newest_seq_);
  }
  db_->exec("INSERT INTO logger_starts VALUES (" + std::to_string(dds::wall_ns()) + ", " +
            std::to_string(::getpid()) + ", " + std::to_string(rows) + ", " +
            std::to_string(last_rx) + ")");
}

nlohmann::json LoggerService::starts_json() const {
  // One entry per start of the logger; after a restart, how long nothing was recorded: from the
  // newest receipt before it to the restart (the samples of that time are missing unless a
  // writer kept them for late joiners).
  nlohmann::json starts = nlohmann::json::array();
  logger::Rows r(*db_, "logger_starts");
  while (r.next()) {
    const auto start = std::get<std::int64_t>(r.value(0));
    const auto before = std::get<std::int64_t>(r.value(3));
    nlohmann::json e = {{"pid", std::get<std::int64_t>(r.value(1))},
                        {"rows_before", std::get<std::int64_t>(r.value(2))}};
    if (before > 0) e["down_s"] = 1e-9 * static_cast<double>(start - before);
    starts.push_back(e);
  }
  return starts;
}

void LoggerService::drain() {
  db_->begin();
  // Every sample goes into its table only; the end of the run reads them back from there.
  auto none = [](const auto&) {};
  drain_topic<msg::State>(state_r_, *tables_["state"], state_writers_,
                          [this](const msg::State& m) { keep(m); });
  drain_topic<msg::Truth>(truth_r_, *tables_["truth"], truth_writers_, [this](const msg::Truth& m) {
    if (m.hdr().flags() & msg::kFlagEndOfRun) end_of_run_seen_ = true;
  });
  drain_topic<msg::Plan>(plan_r_, *tables_["plan"], plan_writers_, none);
  drain_topic<msg::Command>(cmd_r_, *tables_["command"], cmd_writers_, none);
  drain_topic<msg::Residue>(residue_r_, *tables_["residue"], residue_writers_, none);
  drain_topic<msg::Bound>(bound_r_, *tables_["bound"], bound_writers_, none);
  // Estimates are in the table only: the run's rebuild takes them from the residues (the same
  // numbers, indi's estimate of the tick).
  drain_topic<msg::Estimate>(estimate_r_, *tables_["estimate"], estimate_writers_, none);
  // The gust sensor's reports: in the table only (what the worker took from them is in the
  // plans' preview_steps and preview_gust).
  drain_topic<msg::GustReport>(report_r_, *tables_["gust_report"], report_writers_, none);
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

void LoggerService::end_of_run_priority() {
  // The control loop is over, so nothing is left to yield to: the samples still queued and the
  // rebuild get normal priority. At nice 19 on a busy machine their few seconds of work can take
  // minutes of wall time, past launch.sh's wait for the logger. (Linux's nice is per thread:
  // this thread drains the readers and rebuilds.) Without the privilege to raise its priority it
  // goes on where it is.
  if (getpriority(PRIO_PROCESS, 0) > 0 && setpriority(PRIO_PROCESS, 0, 0) != 0) {
    spdlog::debug("end of run: the logger stays at nice {} ({})", getpriority(PRIO_PROCESS, 0),
                  std::strerror(errno));
  }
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
    // Realtime: the plant's last truth ends the run too, should a flood of foreign statuses
    // (keep-last 1) hide the plant's own "finished" from us, and so does its closed journal,
    // should a flood keep both from us (the plant stops waiting for our acknowledgements).
    if ((plant && (plant->service_state() == static_cast<uint16_t>(ServiceState::kFinished) ||
                   plant->service_state() == static_cast<uint16_t>(ServiceState::kFailed))) ||
        (opt_.clock == dds::Clock::kRealtime && (end_of_run_seen_ || plant_journal_closed()))) {
      const auto now = std::chrono::steady_clock::now();
      if (plant_done == std::chrono::steady_clock::time_point::max()) {
        plant_done = now;
        end_of_run_priority();
      }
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
  return {{"state", h.undecodable_state()},
          {"truth", h.undecodable_truth()},
          {"plan", h.undecodable_plan()},
          {"command", h.undecodable_command()},
          {"residue", h.undecodable_residue()},
          {"bound", h.undecodable_bound()},
          {"status", h.undecodable_status()},
          {"estimate", h.undecodable_estimate()},
          {"gust_report", h.undecodable_gust_report()}};
}
}  // namespace

void LoggerService::write_outputs(const std::string& start_iso) {
  const std::string dir = lo_.out_dir;
  // The trajectory and figures exactly as the in-process runner writes them, read back from the
  // database in one pass.
  end_of_run_priority();
  const nlohmann::json journals = import_journals();
  const auto t0 = std::chrono::steady_clock::now();
  // An until_stopped run: its outputs end where the plant ended it.
  const scenario::Scenario run_s = logger::as_recorded(*db_, s_);
  sim::RunOutputs out = rebuild(*db_, run_s, lo_.trajectory ? dir + "/trajectory.csv" : "");
  spdlog::info("rebuilt the run from {} in {:.1f} s", db_path_of(lo_),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  nlohmann::json summary = std::move(out.summary);
  nlohmann::json dist = std::move(out.completeness);
  dist["clock"] = dds::to_string(opt_.clock);
  if (s_.open_ended) dist["until_stopped"] = {{"ended_at_s", run_s.duration_s}};
  dist["rejected"] = rejections_.count();
  dist["rejected_statuses"] = board_->rejected();
  dist["undecodable"] = undecodable(node_.participant());
  // Samples of participants proven foreign, per topic: taken and counted, not stored.
  dist["foreign_samples"] = foreign_taken_;
  // The record is the journals where the network lost samples; what the network delivered beside
  // it (docs/decisions/0024-journal-beside-the-network.md).
  dist["journals"] = journals;
  dist["delivered"] = delivered();
  if (out.states >= 2) dist["run_wall_s"] = out.run_wall_s;
  // Counters from each service's last status.
  nlohmann::json services = nlohmann::json::object();
  for (const std::string svc : {"plant", "indi", "nmpc", "bound", "standby", "gustsensor"}) {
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
    } else if (last_status_.count(svc) > 0) {
      // Heard only by an earlier start of the logger (--append): its last recorded status.
      services[svc] = {{"status", last_status_.at(svc)}, {"state", "recorded before a restart"}};
    }
  }
  dist["services"] = services;
  plans_completeness(journals, services, &dist);
  // The hops between the worker's host and this one put on the plant's host's clock by the
  // offset the workers measured over DDS (their last status), the uncorrected figures beside.
  std::vector<scheme::WorkerClock> clocks;
  for (const char* w : {"nmpc", "standby"}) {
    const auto it = last_status_.find(w);
    if (it == last_status_.end()) continue;
    clocks.push_back({w, it->second.value("clock_offset_ms", 0.0),
                      it->second.value("clock_offset_uncertainty_ms", 0.0),
                      it->second.value("clock_exchanges", 0L)});
  }
  scheme::CorrectedHops hops = scheme::correct_hops(out.latency_ms, clocks);
  if (hops.clock_offset.contains("offset_ms")) {
    spdlog::info("hops {} corrected by the clock offset {} measured: {:.3f} ms +- {:.3f} ms",
                 hops.clock_offset["hops_corrected"].dump(),
                 hops.clock_offset["measured_by"].get<std::string>(),
                 hops.clock_offset["offset_ms"].get<double>(),
                 hops.clock_offset["uncertainty_ms"].get<double>());
  }
  dist["clock_offset"] = std::move(hops.clock_offset);
  const nlohmann::json starts = starts_json();
  dist["logger"] = {{"starts", starts.size()},
                    {"restarts", starts.empty() ? 0 : starts.size() - 1},
                    {"runs", starts}};
  summary["distributed"] = dist;
  summary["latency_ms"] = std::move(hops.latency_ms);
  sim::write_json(summary, dir + "/summary.json");

  nlohmann::json manifest = sim::manifest_json(run_s, dist.value("run_wall_s", 0.0), start_iso);
  manifest["runner"] = std::string("gustguard distributed (") + dds::to_string(opt_.clock) + ")";
  manifest["domain"] = opt_.domain;
  manifest["services"] = services;
  sim::write_json(manifest, dir + "/manifest.json");
  spdlog::info(
      "wrote {}: {} states ({} missing), {} plans, {} commands; {}summary.json, manifest.json", dir,
      out.states, dist["missing_state_seqs"].get<long>(),
      dist["samples"]["plan"].get<std::size_t>(), dist["samples"]["command"].get<std::size_t>(),
      lo_.trajectory ? "trajectory.csv, " : "");
}

}  // namespace gustguard

namespace gustguard {

template <class Msg, class PubSub>
nlohmann::json LoggerService::import_journal(const std::string& path, const std::string& table) {
  // The samples the table holds already (accepted samples of the run): the journal fills the
  // rest. A sample is its seq, and for plans its source too (a standby's plan of the same state
  // is another sample).
  const long n = order_.last_seq();
  constexpr bool kBySource = std::is_same_v<Msg, msg::Plan>;
  constexpr long long kSources = 4;
  std::vector<char> have;
  auto held = [&](long long seq, long long source) -> char& {
    const auto i = static_cast<std::size_t>(kBySource ? seq * kSources + source : seq);
    if (i >= have.size()) have.resize(i + 1, 0);
    return have[i];
  };
  {
    logger::Rows r(*db_, table, "sample_rejected = 0 AND seq >= 0 AND seq <= " + std::to_string(n));
    int c_seq = -1, c_source = -1;
    while (r.next()) {
      if (c_seq < 0)
        for (int c = 0; c < r.columns(); ++c) {
          if (r.name(c) == "seq") c_seq = c;
          if (r.name(c) == "source") c_source = c;
        }
      const logger::Value v = r.value(c_seq);
      long long source = 0;
      if (kBySource && c_source >= 0) {
        const logger::Value w = r.value(c_source);
        if (std::holds_alternative<std::int64_t>(w)) source = std::get<std::int64_t>(w);
      }
      if (std::holds_alternative<std::int64_t>(v) && source >= 0 && source < kSources)
        held(std::get<std::int64_t>(v), source) = 1;
    }
  }
  std::uint64_t filled = 0, refused = 0;
  logger::Table& t = *tables_.at(table);
  db_->begin();
  const dds::JournalRead jr = dds::read_journal<Msg, PubSub>(path, [&](const Msg& m) {
    const long long seq = m.hdr().seq();
    long long source = 0;
    if constexpr (kBySource) source = m.source();
    // The service's own samples, checked as any other: a file is input too.
    if (seq < 0 || seq > n || source < 0 || source >= kSources ||
        !dds::check(m, envelope_).empty()) {
      ++refused;
      return;
    }
    char& h = held(seq, source);
    if (h) return;
    h = 1;
    t.insert(m, 0, false);
    ++filled;
  });
  db_->commit();
  if (!jr.error.empty()) spdlog::error("journal: {}", jr.error);
  if (!jr.closed) spdlog::warn("journal {}: no end marker (its writer did not close it)", path);
  spdlog::info("journal {}: {} samples, {} filled what the network lost", path, jr.samples, filled);
  nlohmann::json j = {{"table", table},
                      {"samples", jr.samples},
                      {"filled", filled},
                      {"refused", refused},
                      {"closed", jr.closed},
                      {"dropped", jr.dropped},
                      {"undecodable", jr.undecodable}};
  if (!jr.error.empty()) j["error"] = jr.error;
  return j;
}

bool LoggerService::plant_journal_closed() const {
  const std::string dir = lo_.journal_dir.empty() ? lo_.out_dir + "/journal" : lo_.journal_dir;
  std::FILE* f = std::fopen((dir + "/plant.truth.journal").c_str(), "rb");
  if (f == nullptr) return false;
  // Journal::close: the end marker, then the counts of samples written and dropped.
  std::uint32_t end = 0;
  std::uint64_t written = 0, dropped = 0;
  const bool ok =
      std::fseek(f, -static_cast<long>(sizeof end + 2 * sizeof written), SEEK_END) == 0 &&
      std::fread(&end, sizeof end, 1, f) == 1 && std::fread(&written, sizeof written, 1, f) == 1 &&
      std::fread(&dropped, sizeof dropped, 1, f) == 1;
  std::fclose(f);
  // A record's bytes there could read as the marker only by chance: the counts must fit the run.
  return ok && end == dds::kJournalEnd && written > 0 && dropped <= written &&
         written <= static_cast<std::uint64_t>(order_.last_seq()) + 1;
}

nlohmann::json LoggerService::import_journals() {
  nlohmann::json out = nlohmann::json::object();
  const std::string dir = lo_.journal_dir.empty() ? lo_.out_dir + "/journal" : lo_.journal_dir;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".journal") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    // <service>.<table>.journal
    const std::string stem = f.stem().string();
    const std::string table = stem.substr(stem.find('.') + 1);
    if (table == "state")
      out[stem] = import_journal<msg::State, msg::StatePubSubType>(f.string(), table);
    else if (table == "truth")
      out[stem] = import_journal<msg::Truth, msg::TruthPubSubType>(f.string(), table);
    else if (table == "command")
      out[stem] = import_journal<msg::Command, msg::CommandPubSubType>(f.string(), table);
    else if (table == "residue")
      out[stem] = import_journal<msg::Residue, msg::ResiduePubSubType>(f.string(), table);
    else if (table == "plan")
      out[stem] = import_journal<msg::Plan, msg::PlanPubSubType>(f.string(), table);
    else
      spdlog::warn("journal {}: no table '{}' takes it", f.string(), table);
  }
  return out;
}

void LoggerService::plans_completeness(const nlohmann::json& journals,
                                       const nlohmann::json& services, nlohmann::json* dist) {
  // What the workers wrote: their journals when merged here (same filesystem), else the
  // samples_out of their last status (a worker on another host: its journal stays there).
  long long written = 0;
  bool journalled = false, known = true;
  for (const char* w : {"nmpc", "standby"}) {
    // <worker>.plan, and <worker>-N.plan of its restarts.
    bool own = false;
    for (const auto& [stem, j] : journals.items()) {
      const std::string head = stem.substr(0, stem.find('.'));
      if (stem.size() < 5 || stem.compare(stem.size() - 5, 5, ".plan") != 0) continue;
      if (head != w && head.rfind(std::string(w) + "-", 0) != 0) continue;
      written += j.value("samples", 0LL);
      own = journalled = true;
    }
    if (own) {
      continue;
    } else if (services.contains(w) && services[w].contains("samples_out")) {
      written += services[w]["samples_out"].get<long long>();
    } else if (w == std::string("nmpc") && s_.closed_loop()) {
      known = false;
    }
  }
  const std::vector<logger::Value> v = db_->row(
      "SELECT COUNT(*) FROM (SELECT DISTINCT seq, source FROM plan WHERE sample_rejected = 0 "
      "AND seq >= 0 AND seq <= " +
      std::to_string(order_.last_seq()) + ")");
  const long long recorded = v.size() == 1 && std::holds_alternative<std::int64_t>(v[0])
                                 ? std::get<std::int64_t>(v[0])
                                 : 0;
  nlohmann::json& missing = (*dist)["missing"];
  missing["plans"] = known ? std::max(0LL, written - recorded) : -1;
  (*dist)["plans"] = {{"written", known ? written : -1},
                      {"recorded", recorded},
                      {"from", journalled ? "the workers' journals" : "the workers' statuses"}};
  // The controllers' record is complete too: every tick's command and residue (indi's journal is
  // on this host), and every plan where the workers' journals were merged.
  bool complete = (*dist)["record_complete"].get<bool>() &&
                  missing.value("command_ticks", 0L) == 0 &&
                  missing.value("residue_ticks", 0L) == 0;
  if (journalled && missing["plans"].get<long long>() != 0) complete = false;
  (*dist)["record_complete"] = complete;
}

nlohmann::json LoggerService::delivered() {
  nlohmann::json j = nlohmann::json::object();
  for (const char* table : {"state", "truth"}) {
    const std::vector<logger::Value> v =
        db_->row(std::string("SELECT COUNT(DISTINCT seq) FROM \"") + table +
                 "\" WHERE sample_rejected = 0 AND receipt_ns > 0 AND seq >= 0 AND seq <= " +
                 std::to_string(order_.last_seq()));
    j[table] = v.size() == 1 && std::holds_alternative<std::int64_t>(v[0])
                   ? std::get<std::int64_t>(v[0])
                   : 0;
  }
  return j;
}

sim::RunOutputs rebuild(logger::Db& db, const scenario::Scenario& s, const std::string& csv_path) {
  const logger::DbRunSource src(db);
  if (csv_path.empty()) return sim::rebuild_run(s, src, {});
  sim::TrajectoryCsv csv(csv_path, sim::trajectory_columns(s));
  sim::RunOutputs o = sim::rebuild_run(s, src, [&](const std::vector<double>& r) { csv.row(r); });
  csv.close();
  return o;
}

}  // namespace gustguard
