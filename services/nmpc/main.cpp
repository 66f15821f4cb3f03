// gustguard-nmpc: the NMPC worker. Solves from the state of each of its ticks with the bound of
// the tick before (online) or the scenario's (offline) and publishes the plan
// (scheme::NmpcStage on DDS samples).
#include "gustguard/dds/service_main.hpp"
#include "nmpc_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-nmpc: the NMPC worker"};
  gustguard::dds::ServiceOptions opt;
  return gustguard::dds::service_main("nmpc", argc, argv, app, opt, [&](auto& o) {
    gustguard::NmpcService svc(o);
    return svc.run();
  });
}
