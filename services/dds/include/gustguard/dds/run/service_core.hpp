#pragma once
// What a consumer service (indi, the bound monitor, the gust sensor) holds besides its DDS
// entities: the run's scenario, the envelope its samples are held to, its clock, its rejection
// count and whether its readers are drained inline, with the mutex that guards the service's state
// against those handlers (architecture.md, "Inline handlers"). A base of the service, so these
// exist before any of its DDS entities and go after them; the node, the readers, the writers and
// the status board stay the service's own members, in the order it creates them.
#include <mutex>
#include <string>

#include "gustguard/dds/admission/envelope.hpp"
#include "gustguard/dds/admission/validation.hpp"
#include "gustguard/dds/participant/participant.hpp"
#include "gustguard/scenario/scenario.hpp"

namespace gustguard::dds {

class ServiceCore {
 protected:
  // `service` names the rejections in the log; the envelope is derived from `s` (envelope_of).
  ServiceCore(const std::string& service, const scenario::Scenario& s, Clock clock,
              bool inline_handlers);

  const scenario::Scenario& s_;
  // What a sample of this run may say (dds::check; docs/architecture.md, "Validation").
  const Envelope envelope_;
  Clock clock_;
  Rejections rejections_;
  // Inline (default): the readers are drained on Fast DDS's receive threads; m_ guards the
  // service's state against them and the status publisher. Off (--waitset): everything on the
  // service's thread, woken by the waitset.
  bool inline_;
  std::mutex m_;
};

}  // namespace gustguard::dds
