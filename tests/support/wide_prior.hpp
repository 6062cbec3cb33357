#pragma once
/// The motion estimator's prior at the onset as shipped until 2026-12-24 (docs/fdi.md, "The prior at the onset"):
/// the tests that keep the README's history with it set it through this one function.
#include "auv/core/motion_fdi.hpp"

namespace auv::test {

/// Sets the wide prior: onset_variance 0.01 (σ 0.1) and learn_rate 0.003/√s (now 0.002 and 0.002).
inline void use_wide_prior(MotionFdiParams& estimator) {
  estimator.onset_variance = 0.01;
  estimator.learn_rate = 0.003;
}

}  // namespace auv::test
