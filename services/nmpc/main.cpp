// gustguard-nmpc: the NMPC worker. Solves from the state of each of its ticks with the bound of
// the tick before (online) or the scenario's (offline) and publishes the plan
// (scheme::NmpcStage on DDS samples).
#include <string>

#include "gustguard/dds/run/service_main.hpp"
#include "nmpc_service.hpp"

int main(int argc, char** argv) {
  CLI::App app{"gustguard-nmpc: the NMPC worker"};
  bool all_states = false;
  app.add_flag("--all-states", all_states,
               "subscribe to every state sample, not only those of the solving ticks (the "
               "comparison in docs/benchmarks.md)");
  bool waitset = false;
  gustguard::dds::add_waitset_flag(app, waitset, "lockstep: drain the readers and solve");
  // The flag is the service's name too: service_main takes `name` by reference and first reads
  // it after parsing the command line.
  bool standby = false;
  std::string name = "nmpc";
  app.add_flag_callback(
      "--standby",
      [&] {
        standby = true;
        name = "standby";
      },
      "the standby worker (service 'standby', plan source 1): solves alongside the primary; its "
      "plans drive indi when the primary's stop (docs/architecture.md)");
  std::string journal;
  app.add_option("--journal", journal,
                 "directory for the worker's own record of every plan it wrote "
                 "(DIR/nmpc.plan.journal, DIR/standby.plan.journal), merged by the logger where "
                 "the network lost samples (launch.sh gives it in realtime)");
  return gustguard::dds::service_main_of<gustguard::NmpcService>(name, argc, argv, app, all_states,
                                                                 waitset, standby, journal);
}
