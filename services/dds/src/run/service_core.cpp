#include "gustguard/dds/run/service_core.hpp"

namespace gustguard::dds {

ServiceCore::ServiceCore(const std::string& service, const scenario::Scenario& s, Clock clock,
                         bool inline_handlers)
    : s_(s),
      envelope_(envelope_of(s)),
      clock_(clock),
      rejections_(service),
      inline_(inline_handlers) {}

}  // namespace gustguard::dds
