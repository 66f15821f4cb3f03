// gustguard-gustsensor: the gust sensor ahead of the wing (sensors.gust_preview). Steps the
// sensor on every plant state and publishes each report, with its stamp and lead time, on
// gustguard/gust_report (model::GustSensor on DDS samples); the preview_nmpc worker predicts
// with them.
#include "gustguard/dds/run/service_main.hpp"
#include "gustsensor_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-gustsensor: the gust sensor ahead of the wing"};
  gustguard::dds::ServiceOptions opt;
  bool waitset = false;
  gustguard::dds::add_waitset_flag(app, waitset, "drain the state reader");
  bool probe = false;
  app.add_flag("--in-scenario", probe,
               "exit 0 if the scenario has a gust sensor (sensors.gust_preview), 1 if not; "
               "nothing is started (launch.sh asks)");
  return gustguard::dds::service_main("gustsensor", argc, argv, app, opt, [&](auto& o) {
    if (probe) return o.scenario.sensors.gust_preview.on ? 0 : 1;
    gustguard::GustSensorService svc(o, waitset);
    return gustguard::dds::run_service(svc);
  });
}
