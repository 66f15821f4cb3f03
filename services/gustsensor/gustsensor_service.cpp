#include "gustsensor_service.hpp"

#include <spdlog/spdlog.h>

#include "gustguard/config/reader.hpp"
#include "gustguard/dds/admission/admission.hpp"
#include "gustguard/dds/run/consumer_loop.hpp"
#include "gustguard/dds/run/end_of_run.hpp"
#include "gustguard/scheme/tick_order.hpp"

namespace gustguard {

using dds::Clock;
using dds::ServiceState;

namespace {
const scenario::Scenario& with_preview(const scenario::Scenario& s) {
  if (!s.sensors.gust_preview.on) {
    throw config::ConfigError(s.file, "sensors.gust_preview", 0,
                              "a section (lead_ms or distance_m, ...): gustguard-gustsensor is "
                              "the sensor it describes");
  }
  return s;
}
}  // namespace

GustSensorService::GustSensorService(const dds::ServiceOptions& opt, bool waitset)
    : dds::ServiceCore("gustsensor", with_preview(opt.scenario), opt.clock, !waitset),
      sensor_(scenario::gust_sensor_config(s_), s_.gust, s_.dt_s),
      workers_(opt.workers),
      node_("gustsensor", opt.domain, opt.clock),
      // Every sample: the sensor's period may be 1 ms, and a realtime report lags its state by
      // the states this reader skipped.
      state_r_(node_.participant(), dds::topic::kState, dds::control_profile(clock_)),
      report_w_(node_.participant(), dds::topic::kGustReport, dds::data_profile(clock_)),
      status_w_(
          dds::make_status_writer<msg::GustSensorStatus, msg::GustSensorStatusPubSubType>(node_)),
      board_(node_.participant(), {"plant", "logger"}),
      state_seqs_(scheme::TickOrder(s_).last_seq(), scheme::TickOrder(s_).last_seq()) {
  dds::serve(node_, state_r_, inline_, m_, [this] { take_states(); });
  dds::start_node(node_, board_, [this] { publish_status(); });
  const model::GustSensorConfig& c = sensor_.config();
  spdlog::info(
      "scenario {}: gust sensor {:.1f} ms ahead, {:.4g} Hz lag, noise {:.4g} m/s, a report every "
      "{} samples, {} clock",
      s_.name, 1e3 * c.lead_s, c.bandwidth_hz, c.noise_std_mps, c.period_samples,
      dds::to_string(clock_));
}

GustSensorService::~GustSensorService() { state_r_.stop_handler(); }

void GustSensorService::publish_status() {
  std::lock_guard<std::mutex> l(m_);
  msg::GustSensorStatus st;
  auto& h = node_.health();
  h.samples_in = state_r_.taken();
  h.samples_out = report_w_.written();
  h.rejected = rejections_.count() + board_.rejected();
  node_.fill(st.health());
  st.reports(reports_);
  st.lead_s(sensor_.config().lead_s);
  status_w_.write(st);
}

void GustSensorService::take_states() {
  const auto step_sensor = [&](const msg::State& sm) {
    if (sm.hdr().flags() & msg::kFlagEndOfRun) end_ = true;
    const long seq = sm.hdr().seq();
    // The library's sensor (the in-process runner's): every report up to sample seq.
    sensor_.step(seq, [&](const model::GustMeasurement& m) {
      dds::from_gust_report(m, &report_msg_);
      dds::stamp(report_msg_.hdr(), seq, -1, sm.hdr().sim_time_s(), 0);
      if (!report_w_.write(report_msg_)) spdlog::warn("gust report {}: write failed", m.seq);
      ++reports_;
    });
    node_.health().last_seq = seq;
  };
  msg::State taken;
  dds::take_admitted_states(rejections_, state_r_, state_writers_, envelope_, state_seqs_, taken,
                            step_sensor);
}

int GustSensorService::run() {
  dds::ConsumerLoop loop;
  loop.take_inputs = [this] {
    if (!inline_) take_states();
  };
  // The reports: every worker and the logger; the state reader too (best effort in realtime: it
  // drops what comes before it matched).
  loop.outputs_matched = [this] {
    return report_w_.matched() >= 1 + workers_ && state_r_.matched() >= 1;
  };
  loop.step = [this] {
    std::lock_guard<std::mutex> l(m_);
    return end_;
  };
  loop.inputs_taken = [this] { return state_r_.taken(); };
  dds::run_consumer(node_, board_, true, loop);
  state_r_.stop_handler();
  dds::wait_for_readers(node_, &board_, dds::kConsumerAckLimit,
                        [this](auto slice) { return report_w_.wait_acked(slice); });
  spdlog::info("done: {} states, {} reports", state_r_.taken(), reports_);
  node_.set_state(ServiceState::kFinished);
  status_w_.wait_acked(node_.stop_requested() ? std::chrono::milliseconds(100)
                                              : std::chrono::milliseconds(500));
  return 0;
}

}  // namespace gustguard
