// gustguard-bound: the bound monitor. Folds each residue into the sliding window and publishes
// the bound the next tick's tightening uses (scheme::BoundStage on DDS samples).
#include "bound_service.hpp"
#include "gustguard/dds/run/service_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-bound: the online residue bound"};
  bool waitset = false;
  gustguard::dds::add_waitset_flag(app, waitset, "drain the residue reader");
  return gustguard::dds::service_main_of<gustguard::BoundService>("bound", argc, argv, app,
                                                                  waitset);
}
