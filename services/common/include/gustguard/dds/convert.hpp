#pragma once
// Conversions between the generated topic types and the library types, and sample validation.
// A sample that fails validation (wrong IDL version, non-finite or out-of-range field, bad
// horizon) is rejected: the reader counts and logs it and it never reaches a library.
#include <string>

#include "gustguard/model/types.hpp"
#include "gustguard/nmpc/plan.hpp"
#include "gustguard/scheme/stages.hpp"
#include "gustguard_topics.h"

namespace gustguard::dds {

// Each returns an empty string if the sample is valid, else why not.
std::string check(const msg::Header& h);
std::string check(const msg::State& m);
std::string check(const msg::Truth& m);
std::string check(const msg::Plan& m);
std::string check(const msg::Command& m);
std::string check(const msg::Residue& m);
std::string check(const msg::Bound& m);

model::State to_state(const msg::State& m);
void from_state(const model::State& x, msg::State* m);

nmpc::Plan to_plan(const msg::Plan& m);
void from_plan(const nmpc::Plan& p, msg::Plan* m);  // header filled by the caller (stamp)

scheme::CommandSample to_command(const msg::Command& m);
void from_command(const scheme::CommandSample& c, msg::Command* m);

scheme::ResidueSample to_residue(const msg::Residue& m);
void from_residue(const scheme::ResidueSample& r, msg::Residue* m);

scheme::BoundSample to_bound(const msg::Bound& m);
void from_bound(const scheme::BoundSample& b, msg::Bound* m);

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
