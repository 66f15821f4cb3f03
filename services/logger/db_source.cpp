#include "db_source.hpp"

#include <string>

#include "gustguard/dds/io/convert.hpp"

namespace gustguard::logger {

namespace {

// One table's accepted rows in `order`, each decoded into a Msg and converted by `conv`.
template <class Msg, class T, class Conv>
class DbStream : public sim::Stream<T> {
 public:
  DbStream(Db& db, const char* table, const std::string& where, const std::string& order, Conv conv)
      : rows_(db, table, "sample_rejected = 0" + where, order), conv_(conv) {}
  bool next(T* out) override {
    if (!rows_.next()) return false;
    Msg m;
    decode(rows_, &m);
    *out = conv_(m);
    return true;
  }

 private:
  Rows rows_;
  Conv conv_;
};

template <class Msg, class T, class Conv>
std::unique_ptr<sim::Stream<T>> stream(Db& db, const char* table, const std::string& order,
                                       Conv conv, const std::string& where = "") {
  return std::make_unique<DbStream<Msg, T, Conv>>(db, table, where, order, conv);
}

sim::PlanRow plan_row(const msg::Plan& m) { return {dds::to_plan(m), m.hdr().publish_ns()}; }

}  // namespace

std::unique_ptr<sim::Stream<sim::StateRow>> DbRunSource::read_states() const {
  return stream<msg::State, sim::StateRow>(db_, "state", "seq, rowid", [](const msg::State& m) {
    return sim::StateRow{static_cast<long>(m.hdr().seq()), m.hdr().publish_ns()};
  });
}

std::unique_ptr<sim::Stream<sim::TruthSample>> DbRunSource::read_truth() const {
  return stream<msg::Truth, sim::TruthSample>(db_, "truth", "seq, rowid", [](const msg::Truth& m) {
    sim::TruthSample t;
    t.seq = m.hdr().seq();
    t.t = m.hdr().sim_time_s();
    for (int i = 0; i < model::kNx; ++i) t.x[i] = m.x()[i];
    t.gust_mps = m.gust_mps();
    t.beta_c = m.beta_c();
    t.command_age_ms = m.command_age_ms();
    t.command_source = m.command_source();
    return t;
  });
}

std::unique_ptr<sim::Stream<sim::PlanRow>> DbRunSource::read_plans() const {
  return stream<msg::Plan, sim::PlanRow>(db_, "plan", "tick, source, rowid", plan_row);
}

std::unique_ptr<sim::Stream<sim::PlanRow>> DbRunSource::read_plans_of(long tick) const {
  return stream<msg::Plan, sim::PlanRow>(db_, "plan", "source, rowid", plan_row,
                                         " AND tick = " + std::to_string(tick));
}

std::unique_ptr<sim::Stream<sim::CommandRow>> DbRunSource::read_commands() const {
  return stream<msg::Command, sim::CommandRow>(
      db_, "command", "tick, rowid", [](const msg::Command& m) {
        return sim::CommandRow{dds::to_command(m), m.hdr().publish_ns(), m.plan_publish_ns()};
      });
}

std::unique_ptr<sim::Stream<scheme::ResidueSample>> DbRunSource::read_residues() const {
  return stream<msg::Residue, scheme::ResidueSample>(
      db_, "residue", "tick, rowid", [](const msg::Residue& m) { return dds::to_residue(m); });
}

std::unique_ptr<sim::Stream<scheme::BoundSample>> DbRunSource::read_bounds() const {
  return stream<msg::Bound, scheme::BoundSample>(
      db_, "bound", "tick, rowid", [](const msg::Bound& m) { return dds::to_bound(m); });
}

scenario::Scenario as_recorded(Db& db, const scenario::Scenario& s) {
  if (!s.open_ended) return s;
  auto seq_of = [&](const std::string& sql) -> long {
    const std::vector<Value> v = db.row(sql);
    if (v.size() == 1 && std::holds_alternative<std::int64_t>(v[0]))
      return static_cast<long>(std::get<std::int64_t>(v[0]));
    return -1;
  };
  long end = -1;
  for (const char* table : {"truth", "state"}) {
    end = seq_of(std::string("SELECT MIN(seq) FROM \"") + table +
                 "\" WHERE sample_rejected = 0 AND seq >= 0 AND (flags & " +
                 std::to_string(msg::kFlagEndOfRun) + ") != 0");
    if (end >= 0) break;
  }
  if (end < 0) end = seq_of("SELECT MAX(seq) FROM truth WHERE sample_rejected = 0 AND seq >= 0");
  scenario::Scenario r = s;
  if (end >= 0) r.duration_s = static_cast<double>(end) * s.dt_s;
  return r;
}

}  // namespace gustguard::logger
