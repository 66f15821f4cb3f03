#pragma once
#include <memory>
#include <mutex>

#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/io/convert.hpp"
#include "gustguard/dds/run/node.hpp"
#include "gustguard/dds/run/service_core.hpp"
#include "gustguard/dds/run/service_main.hpp"
#include "gustguard/dds/run/status_board.hpp"
#include "gustguard/model/gust_sensor.hpp"
#include "gustguard/scheme/sample_gate.hpp"

namespace gustguard {

// gustguard-gustsensor: the gust sensor ahead of the wing (model::GustSensor) on DDS. It has no
// clock of its own: each plant state it takes steps the sensor to that sample, and every report
// on the way goes out on gustguard/gust_report, so that the reports of a lockstep run are those
// of the in-process runner.
class GustSensorService : private dds::ServiceCore {
 public:
  // waitset: drain the state reader on the service's thread (for comparison).
  explicit GustSensorService(const dds::ServiceOptions& opt, bool waitset = false);
  ~GustSensorService();
  int run();

 private:
  void take_states();
  void publish_status();

  model::GustSensor sensor_;
  int workers_;  // NMPC workers reading the reports (2 with a standby)
  dds::Node node_;
  dds::StateReader state_r_;
  dds::GustReportWriter report_w_;
  dds::StatusWriter<msg::GustSensorStatus, msg::GustSensorStatusPubSubType> status_w_;
  dds::StatusBoard board_;
  // Inline (default): states are taken and the reports written on Fast DDS's receive thread
  // (architecture.md, "Inline handlers"); m_ (ServiceCore) guards what follows against it and the
  // status.
  msg::GustReport report_msg_;
  bool end_ = false;
  std::uint64_t reports_ = 0;
  scheme::TickGate state_seqs_;
  scheme::WriterGate state_writers_{1, 0.3, {"plant"}};
};

}  // namespace gustguard
