// gustguard-indi: filters every state sample, combines the newest plan with INDI and publishes the
// command and the residue of each control tick (scheme::IndiStage on DDS samples).
#include "gustguard/dds/service_main.hpp"
#include "indi_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-indi: INDI and the command of every tick"};
  gustguard::dds::ServiceOptions opt;
  bool waitset = false;
  app.add_flag("--waitset", waitset,
               "drain the readers on the service's thread, woken by a waitset, instead of inline "
               "on Fast DDS's receive threads (for comparison)");
  return gustguard::dds::service_main("indi", argc, argv, app, opt, [&](auto& o) {
    gustguard::IndiService svc(o, waitset);
    return gustguard::dds::run_service(svc);
  });
}
