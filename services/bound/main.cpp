// gustguard-bound: the bound monitor. Folds each residue into the sliding window and publishes
// the bound the next tick's tightening uses (scheme::BoundStage on DDS samples).
#include "bound_service.hpp"
#include "gustguard/dds/run/service_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-bound: the online residue bound"};
  gustguard::dds::ServiceOptions opt;
  bool waitset = false;
  app.add_flag("--waitset", waitset,
               "drain the residue reader on the service's thread, woken by a waitset, instead "
               "of inline on Fast DDS's receive thread (for comparison)");
  return gustguard::dds::service_main("bound", argc, argv, app, opt, [&](auto& o) {
    gustguard::BoundService svc(o, waitset);
    return gustguard::dds::run_service(svc);
  });
}
