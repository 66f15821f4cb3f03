#pragma once
// The paper's wing, the model most unit tests run on, read in one place.
#include "gustguard/model/params.hpp"

namespace gustguard::test {

// deploy/params/paper.yaml, read once per test program.
inline const model::Params& paper_params() {
  static const model::Params p = model::load_params("paper");
  return p;
}

}  // namespace gustguard::test
