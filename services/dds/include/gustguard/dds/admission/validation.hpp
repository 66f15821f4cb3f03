#pragma once
// Validation of every decoded sample a service takes: IDL version, the header's numbers, every
// field finite and within the run's physical envelope (envelope.hpp), a plan's shape. A sample
// that fails is rejected: the reader counts and logs it and it never reaches a library. (Samples
// that cannot even be decoded never get here: guarded_type.hpp.) Whether a sample's tick fits the
// run (monotone per writer, not from the far future) is a rule of the tick, in libs/scheme.
#include <cstdint>
#include <string>

#include "gustguard/dds/admission/envelope.hpp"
#include "gustguard_topics.h"

namespace gustguard::dds {

// Each returns an empty string if the sample is valid, else why not.
std::string check(const msg::Header& h, const Envelope& e);
std::string check(const msg::State& m, const Envelope& e);
std::string check(const msg::Truth& m, const Envelope& e);
std::string check(const msg::Plan& m, const Envelope& e);
std::string check(const msg::Command& m, const Envelope& e);
std::string check(const msg::Residue& m, const Envelope& e);
std::string check(const msg::Estimate& m, const Envelope& e);
std::string check(const msg::GustReport& m, const Envelope& e);
std::string check(const msg::Bound& m, const Envelope& e);
// A status: IDL version, a known service state and clock.
std::string check(const msg::ServiceHealth& h);

// Rejection bookkeeping: counts, and logs the first few and then one in a thousand.
class Rejections {
 public:
  explicit Rejections(std::string service) : service_(std::move(service)) {}
  // True if `why` is empty (valid); otherwise counts and logs, returns false.
  bool accept(const std::string& topic_name, long long seq, const std::string& why);
  std::uint64_t count() const { return count_; }

 private:
  std::string service_;
  std::uint64_t count_ = 0;
};

}  // namespace gustguard::dds
