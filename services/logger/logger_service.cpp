#include "logger_service.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <variant>

#include "gustguard/dds/convert.hpp"
#include "gustguard/dds/fields.hpp"
#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scheme/run_summary.hpp"
#include "gustguard/sim/run.hpp"

namespace gustguard {

using dds::ServiceState;
using Value = std::variant<std::int64_t, double, std::string>;

// The run's database: WAL, one transaction per batch of samples.
class Db {
 public:
  explicit Db(const std::string& path, bool create) {
    const int flags = create ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string e = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw std::runtime_error("cannot open " + path + ": " + e);
    }
    if (create) {
      exec("PRAGMA journal_mode=WAL");
      exec("PRAGMA synchronous=NORMAL");
    }
  }
  ~Db() {
    if (in_tx_) exec("COMMIT");
    sqlite3_close(db_);
  }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string e = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("sqlite: " + e + " in: " + sql.substr(0, 200));
    }
  }
  void begin() {
    if (!in_tx_) exec("BEGIN");
    in_tx_ = true;
  }
  void commit() {
    if (in_tx_) exec("COMMIT");
    in_tx_ = false;
  }
  sqlite3* get() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  bool in_tx_ = false;
};

// One table per topic: the sample's every field (fields.hpp), the time of receipt and whether the
// sample was rejected by validation.
class Table {
 public:
  template <class Msg>
  Table(Db& db, const std::string& name, const Msg& proto) : db_(db), name_(name) {
    std::string cols, marks;
    int n = 0;
    dds::fields::visit(proto, [&](const std::string& c, auto v) {
      using T = decltype(v);
      const char* type = std::is_same_v<T, double>        ? "REAL"
                         : std::is_same_v<T, std::string> ? "TEXT"
                                                          : "INTEGER";
      cols += "\"" + c + "\" " + type + ", ";
      marks += "?,";
      ++n;
    });
    cols += "receipt_ns INTEGER, sample_rejected INTEGER";
    marks += "?,?";
    db.exec("CREATE TABLE IF NOT EXISTS \"" + name + "\" (" + cols + ")");
    const std::string sql = "INSERT INTO \"" + name + "\" VALUES (" + marks + ")";
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &insert_, nullptr) != SQLITE_OK) {
      throw std::runtime_error("sqlite: " + std::string(sqlite3_errmsg(db.get())));
    }
  }
  ~Table() { sqlite3_finalize(insert_); }

  template <class Msg>
  void insert(const Msg& m, std::uint64_t receipt_ns, bool rejected) {
    int i = 1;
    dds::fields::visit(m, [&](const std::string&, auto v) { bind(i++, v); });
    sqlite3_bind_int64(insert_, i++, static_cast<sqlite3_int64>(receipt_ns));
    sqlite3_bind_int64(insert_, i++, rejected ? 1 : 0);
    if (sqlite3_step(insert_) != SQLITE_DONE) {
      throw std::runtime_error("sqlite insert into " + name_ + ": " + sqlite3_errmsg(db_.get()));
    }
    sqlite3_reset(insert_);
    ++rows_;
  }
  void insert_values(const std::vector<Value>& values, std::uint64_t receipt_ns) {
    int i = 1;
    for (const auto& v : values) std::visit([&](const auto& x) { bind(i++, x); }, v);
    sqlite3_bind_int64(insert_, i++, static_cast<sqlite3_int64>(receipt_ns));
    sqlite3_bind_int64(insert_, i++, 0);
    if (sqlite3_step(insert_) != SQLITE_DONE) {
      throw std::runtime_error("sqlite insert into " + name_ + ": " + sqlite3_errmsg(db_.get()));
    }
    sqlite3_reset(insert_);
    ++rows_;
  }
  std::uint64_t rows() const { return rows_; }

 private:
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(insert_, i, v); }
  void bind(int i, double v) {
    if (std::isfinite(v))
      sqlite3_bind_double(insert_, i, v);
    else
      sqlite3_bind_null(insert_, i);  // SQLite has no NaN; NULL says "not a number"
  }
  void bind(int i, const std::string& v) {
    sqlite3_bind_text(insert_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  Db& db_;
  std::string name_;
  sqlite3_stmt* insert_ = nullptr;
  std::uint64_t rows_ = 0;
};

namespace {
std::string db_path_of(const LoggerService::Options& lo) {
  return lo.db_path.empty() ? lo.out_dir + "/log.db" : lo.db_path;
}
std::unique_ptr<Db> open_fresh(const LoggerService::Options& lo) {
  std::filesystem::create_directories(lo.out_dir);
  const std::string p = db_path_of(lo);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(p + suffix);
  return std::make_unique<Db>(p, true);
}
}  // namespace

LoggerService::LoggerService(const dds::ServiceOptions& opt, const Options& lo)
    : opt_(opt),
      s_(opt.scenario),
      lo_(lo),
      n_(opt.scenario.samples()),
      ticks_per_period_(std::lround(opt.scenario.controller.control_period_s / opt.scenario.dt_s)),
      db_(open_fresh(lo)),
      node_("logger", opt.domain, opt.clock),
      state_r_(node_.participant(), dds::topic::kState, dds::kLoggerProfile),
      truth_r_(node_.participant(), dds::topic::kTruth, dds::kLoggerProfile),
      plan_r_(node_.participant(), dds::topic::kPlan, dds::kLoggerProfile),
      cmd_r_(node_.participant(), dds::topic::kCommand, dds::kLoggerProfile),
      residue_r_(node_.participant(), dds::topic::kResidue, dds::kLoggerProfile),
      bound_r_(node_.participant(), dds::topic::kBound, dds::kLoggerProfile),
      status_w_(dds::make_status_writer<msg::LoggerStatus, msg::LoggerStatusPubSubType>(node_)) {
  if (lo_.expect.empty()) {
    lo_.expect = {"plant"};
    if (s_.closed_loop()) lo_.expect.insert(lo_.expect.end(), {"indi", "nmpc", "bound"});
  }
  board_ = std::make_unique<dds::StatusBoard>(
      node_.participant(), std::vector<std::string>{"plant", "indi", "nmpc", "bound"});
  tables_["state"] = std::make_unique<Table>(*db_, "state", msg::State{});
  tables_["truth"] = std::make_unique<Table>(*db_, "truth", msg::Truth{});
  tables_["plan"] = std::make_unique<Table>(*db_, "plan", msg::Plan{});
  tables_["command"] = std::make_unique<Table>(*db_, "command", msg::Command{});
  tables_["residue"] = std::make_unique<Table>(*db_, "residue", msg::Residue{});
  tables_["bound"] = std::make_unique<Table>(*db_, "bound", msg::Bound{});
  tables_["status_plant"] = std::make_unique<Table>(*db_, "status_plant", msg::PlantStatus{});
  tables_["status_indi"] = std::make_unique<Table>(*db_, "status_indi", msg::IndiStatus{});
  tables_["status_nmpc"] = std::make_unique<Table>(*db_, "status_nmpc", msg::NmpcStatus{});
  tables_["status_bound"] = std::make_unique<Table>(*db_, "status_bound", msg::BoundStatus{});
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
  h.rejected = rejected_;
  h.last_seq = state_max_seq_;
  node_.fill(st.health());
  std::uint64_t rows = 0;
  for (const auto& [_, t] : tables_) rows += t->rows();
  st.rows(rows);
  const long have = static_cast<long>(state_pub_ns_.size());
  st.seq_gaps(static_cast<std::uint64_t>(std::max(0L, state_max_seq_ + 1 - have)));
  st.pending_rows(0);
  status_w_.write(st);
}

void LoggerService::drain() {
  std::uint64_t rx = 0;
  auto judge = [&](const auto& m) {
    const bool ok = dds::check(m).empty();
    if (!ok) {
      ++rejected_;
      spdlog::warn("sample seq {} rejected: {}", m.hdr().seq(), dds::check(m));
    }
    return ok;
  };
  db_->begin();
  {
    msg::State m;
    while (state_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["state"]->insert(m, rx, !ok);
      if (!ok) continue;
      state_pub_ns_[m.hdr().seq()] = m.hdr().publish_ns();
      state_max_seq_ = std::max<long>(state_max_seq_, m.hdr().seq());
    }
  }
  {
    msg::Truth m;
    while (truth_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["truth"]->insert(m, rx, !ok);
      if (!ok) continue;
      truth_[m.hdr().seq()] = m;
      if (m.hdr().flags() & msg::kFlagEndOfRun) end_seen_ = true;
    }
  }
  {
    msg::Plan m;
    while (plan_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["plan"]->insert(m, rx, !ok);
      if (ok) plans_[m.hdr().tick()] = m;
    }
  }
  {
    msg::Command m;
    while (cmd_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["command"]->insert(m, rx, !ok);
      if (ok) commands_[m.hdr().tick()] = m;
    }
  }
  {
    msg::Residue m;
    while (residue_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["residue"]->insert(m, rx, !ok);
      if (ok) residues_[m.hdr().tick()] = m;
    }
  }
  {
    msg::Bound m;
    while (bound_r_.take(m, &rx)) {
      const bool ok = judge(m);
      tables_["bound"]->insert(m, rx, !ok);
      if (ok) bounds_[m.hdr().tick()] = m;
    }
  }
  board_->poll([&](const std::string& svc, const msg::ServiceHealth&,
                   const std::function<void(const dds::StatusBoard::FieldSink&)>& visit) {
    std::vector<Value> values;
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
nlohmann::json stats_ms(std::vector<double> v) {
  // No samples on this hop (open loop): zeros with n = 0, so readers find every key.
  if (v.empty()) return {{"median", 0.0}, {"p99", 0.0}, {"max", 0.0}, {"n", 0}};
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double idx = p * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(idx));
    const size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
  };
  return {{"median", q(0.5)}, {"p99", q(0.99)}, {"max", v.back()}, {"n", v.size()}};
}
double ms_between(std::uint64_t from_ns, std::uint64_t to_ns) {
  return (static_cast<double>(to_ns) - static_cast<double>(from_ns)) * 1e-6;
}
}  // namespace

// The in-process StagedScheme's extra trajectory columns (scheme::StagedScheme::columns()),
// rebuilt from the logged plan, command, residue and bound of each tick.
const std::vector<std::string> LoggerService::kStagedColumns = {
    "alpha_pred_1", "solve_ms", "w_alpha",     "w_res_alpha", "wbar_used",
    "wbar_online",  "u0",       "beta_d",      "alpha_lo_1",  "alpha_hi_1",
    "slack_1",      "plan_age", "nmpc_status", "fallback"};

std::vector<double> LoggerService::tick_values(long k) const {
  std::vector<double> v(kStagedColumns.size(), 0.0);
  const auto c = commands_.find(k);
  const auto r = residues_.find(k);
  const auto b = bounds_.find(k);
  const auto solved = plans_.find(k);
  double status = static_cast<double>(static_cast<int>(nmpc::SolveStatus::kNotSolved));
  if (solved != plans_.end()) {
    v[1] = solved->second.solve_ms();
    status = solved->second.status();
  }
  if (r != residues_.end()) {
    v[2] = r->second.w_alpha();
    v[3] = r->second.w_res_alpha();
  }
  if (b != bounds_.end()) v[5] = b->second.wbar();
  if (c != commands_.end()) {
    v[6] = c->second.u0();
    v[7] = c->second.beta_d();
    v[13] = c->second.fallback() ? 1.0 : 0.0;
    const auto used = plans_.find(c->second.plan_tick());
    if (c->second.plan_tick() >= 0 && used != plans_.end()) {
      const msg::Plan& p = used->second;
      const int age = static_cast<int>(c->second.plan_age());
      const int i = std::clamp(age, 0, std::max(0, p.horizon() - 1));
      v[0] = p.x()[i + 1][model::kAlpha];
      v[4] = p.wbar();
      v[8] = p.alpha_lo()[i];
      v[9] = p.alpha_hi()[i];
      v[10] = p.slack()[i];
      v[11] = age;
    }
  }
  v[12] = status;
  return v;
}

// The in-process StagedScheme::summarize() figures, from the logged samples, through the same
// accumulator.
void LoggerService::summarize_scheme(nlohmann::json* summary) const {
  scheme::RunSummary sum;
  for (const auto& [k, p] : plans_) {
    sum.add_solve(static_cast<nmpc::SolveStatus>(p.status()), p.iterations(), p.solve_ms());
  }
  for (const auto& [k, c] : commands_) {
    sum.add_command(c.saturated(), c.fallback());
    const auto used = plans_.find(c.plan_tick());
    if (c.plan_tick() >= 0 && used != plans_.end()) {
      for (int j = 0; j < used->second.horizon(); ++j) sum.add_slack(used->second.slack()[j]);
    }
  }
  for (const auto& [k, r] : residues_) sum.add_residue(r.valid(), r.w_res_alpha());
  const bool online = s_.controller.wbar_online;
  if (online) {
    for (const auto& [k, b] : bounds_) sum.add_bound(b.wbar());
  }
  sum.write(summary, online, s_.controller.wbar);
}

void LoggerService::write_outputs(const std::string& start_iso) {
  const std::string dir = lo_.out_dir;
  // The trajectory exactly as the in-process runner writes it: one row per truth sample.
  sim::Trajectory tr;
  tr.columns = {"t", "h", "alpha", "hdot", "alphadot", "beta", "beta_c", "gust"};
  const bool staged = s_.closed_loop();
  if (staged) tr.columns.insert(tr.columns.end(), kStagedColumns.begin(), kStagedColumns.end());
  for (const auto& [seq, m] : truth_) {
    const auto& x = m.x();
    std::vector<double> row = {m.hdr().sim_time_s(), x[0],        x[1], x[2], x[3], x[4],
                               m.beta_c(),           m.gust_mps()};
    if (staged) {
      const std::vector<double> extra = tick_values(seq / ticks_per_period_);
      row.insert(row.end(), extra.begin(), extra.end());
    }
    tr.rows.push_back(std::move(row));
  }
  sim::write_trajectory_csv(tr, dir + "/trajectory.csv");

  nlohmann::json summary = sim::summary_json(s_, tr);
  if (staged) summarize_scheme(&summary);
  // Completeness: what the logger holds against what a full run has.
  const long ticks = n_ / ticks_per_period_ + 1;
  long missing_states = 0;
  for (long i = 0; i <= std::max(state_max_seq_, n_); ++i)
    missing_states += state_pub_ns_.count(i) ? 0 : 1;
  nlohmann::json dist = {{"clock", dds::to_string(opt_.clock)},
                         {"samples",
                          {{"state", state_pub_ns_.size()},
                           {"truth", truth_.size()},
                           {"plan", plans_.size()},
                           {"command", commands_.size()},
                           {"residue", residues_.size()},
                           {"bound", bounds_.size()}}},
                         {"expected_samples", n_ + 1},
                         {"expected_ticks", ticks},
                         {"missing_state_seqs", missing_states},
                         {"rejected", rejected_},
                         {"end_of_run_seen", end_seen_}};
  if (state_pub_ns_.size() >= 2) {
    dist["run_wall_s"] =
        ms_between(state_pub_ns_.begin()->second, state_pub_ns_.rbegin()->second) * 1e-3;
  }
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
                       {"status", last_status_[svc]}};
    }
  }
  dist["services"] = services;
  summary["distributed"] = dist;

  // Per-hop latencies from the publish stamps.
  std::vector<double> state_plan, state_cmd, plan_cmd;
  for (const auto& [tick, p] : plans_) {
    const auto it = state_pub_ns_.find(p.hdr().seq());
    if (it != state_pub_ns_.end())
      state_plan.push_back(ms_between(it->second, p.hdr().publish_ns()));
  }
  for (const auto& [tick, c] : commands_) {
    const auto it = state_pub_ns_.find(c.hdr().seq());
    if (it != state_pub_ns_.end())
      state_cmd.push_back(ms_between(it->second, c.hdr().publish_ns()));
    if (c.plan_publish_ns() != 0)
      plan_cmd.push_back(ms_between(c.plan_publish_ns(), c.hdr().publish_ns()));
  }
  summary["latency_ms"] = {{"state_to_plan", stats_ms(state_plan)},
                           {"state_to_command", stats_ms(state_cmd)},
                           {"plan_to_command", stats_ms(plan_cmd)}};
  sim::write_json(summary, dir + "/summary.json");

  nlohmann::json manifest = sim::manifest_json(s_, dist.value("run_wall_s", 0.0), start_iso);
  manifest["runner"] = std::string("gustguard distributed (") + dds::to_string(opt_.clock) + ")";
  manifest["domain"] = opt_.domain;
  manifest["services"] = services;
  sim::write_json(manifest, dir + "/manifest.json");
  spdlog::info(
      "wrote {}: {} states ({} missing), {} plans, {} commands; trajectory.csv, summary.json, "
      "manifest.json",
      dir, state_pub_ns_.size(), missing_states, plans_.size(), commands_.size());
}

int LoggerService::export_csv(const std::string& db_path, const std::string& dir) {
  if (!std::filesystem::exists(db_path)) {
    spdlog::error("no database {}", db_path);
    return 2;
  }
  std::filesystem::create_directories(dir);
  Db db(db_path, false);
  std::vector<std::string> tables;
  {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db.get(), "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name",
                       -1, &st, nullptr);
    while (sqlite3_step(st) == SQLITE_ROW) {
      tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
    }
    sqlite3_finalize(st);
  }
  for (const auto& t : tables) {
    sqlite3_stmt* st = nullptr;
    const std::string sql = "SELECT * FROM \"" + t + "\" ORDER BY rowid";
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &st, nullptr) != SQLITE_OK) continue;
    const std::string path = dir + "/" + t + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) throw std::runtime_error("cannot write " + path);
    const int nc = sqlite3_column_count(st);
    for (int c = 0; c < nc; ++c) std::fprintf(f, "%s%s", c ? "," : "", sqlite3_column_name(st, c));
    std::fputc('\n', f);
    long rows = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < nc; ++c) {
        if (c) std::fputc(',', f);
        switch (sqlite3_column_type(st, c)) {
          case SQLITE_INTEGER:
            std::fprintf(f, "%lld", static_cast<long long>(sqlite3_column_int64(st, c)));
            break;
          case SQLITE_FLOAT:
            std::fprintf(f, "%.17g", sqlite3_column_double(st, c));
            break;
          case SQLITE_NULL:
            std::fputs("nan", f);
            break;
          default: {
            std::string s(reinterpret_cast<const char*>(sqlite3_column_text(st, c)));
            std::fprintf(f, "\"%s\"", s.c_str());
          }
        }
      }
      std::fputc('\n', f);
      ++rows;
    }
    sqlite3_finalize(st);
    std::fclose(f);
    spdlog::info("{}: {} rows", path, rows);
  }
  return 0;
}

}  // namespace gustguard
