// gustguard-plant: the simulated wing on DDS. Publishes the measured state (1 kHz) and the truth,
// applies indi's command; lockstep (waits for the command of each tick) or realtime (1 kHz
// wall-clock loop, zero-order hold, stale-command rule).
#include "gustguard/dds/run/service_main.hpp"
#include "plant_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-plant: the simulated wing on DDS"};
  gustguard::dds::ServiceOptions opt;
  gustguard::PlantService::Options po;
  app.add_option("--expect", po.expect,
                 "services the start barrier waits for (default: logger, and indi, nmpc, bound "
                 "in closed loop)")
      ->delimiter(',');
  app.add_option("--start-timeout", po.start_timeout_s, "[s] give up the start barrier after this");
  app.add_option("--tick-timeout", po.tick_timeout_s,
                 "[s] lockstep: give up waiting for a tick's command after this");
  app.add_option("--journal", po.journal_dir,
                 "directory for the plant's own record of every state and truth it wrote "
                 "(DIR/plant.state.journal, DIR/plant.truth.journal), merged by the logger where "
                 "the network lost samples (launch.sh gives it in realtime)");
  return gustguard::dds::service_main("plant", argc, argv, app, opt, [&](auto& o) {
    gustguard::PlantService svc(o, po);
    return gustguard::dds::run_service(svc);
  });
}
