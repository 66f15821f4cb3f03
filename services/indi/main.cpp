// gustguard-indi: filters every state sample, combines the newest plan with INDI and publishes the
// command and the residue of each control tick (scheme::IndiStage on DDS samples).
#include <string>

#include "gustguard/dds/run/service_main.hpp"
#include "indi_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-indi: INDI and the command of every tick"};
  bool waitset = false;
  gustguard::dds::add_waitset_flag(app, waitset, "drain the readers", "threads");
  std::string journal;
  app.add_option("--journal", journal,
                 "directory for indi's own record of every command and residue it wrote "
                 "(DIR/indi.command.journal, DIR/indi.residue.journal), merged by the logger where "
                 "the network lost samples (launch.sh gives it in realtime)");
  return gustguard::dds::service_main_of<gustguard::IndiService>("indi", argc, argv, app, waitset,
                                                                 journal);
}
