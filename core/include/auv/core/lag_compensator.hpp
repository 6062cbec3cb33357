#pragma once
/// [project, issue 12 item 4] Thrust-lag compensation: a lead-lag on each thruster's command,
/// C(s) = (τs + 1)/(ατs + 1). Cascaded with the thrusters' first-order lag 1/(τs + 1) of the same τ, the delivered
/// thrust follows the allocation through 1/(ατs + 1): α times the lag, at a high-frequency command gain of 1/α.
/// Discretised by Tustin at the control period. Allocation-free, no exceptions.
#include "auv/core/types.hpp"

namespace auv {

/// Tuning of the lag compensation (controller.lag_compensation).
struct LagCompensationParams {
  bool enabled = false;     ///< compensate thrusters.lag_s (needs it > 0)
  double lead_ratio = 0.2;  ///< α ∈ (0, 1): the lag left, as a fraction of τ; 1/α is the command's high-frequency gain
};

/// One lead-lag per thruster. Its state is the command as clipped (±umax), so a saturated thruster does not wind the
/// filter up: what it remembers is what the thruster was asked for.
class LagCompensator {
 public:
  /// lag_s: τ, the thrusters' lag as calibrated (s); ≤ 0 makes apply() the identity.
  LagCompensator(double lag_s, double lead_ratio) : lag_s_(lag_s), ratio_(lead_ratio) {}
  /// Forgets the past: the next apply() starts from its input (no kick on the first command).
  void reset() { started_ = false; }
  /// The command for allocation u over a control period dt (s), before clipping; umax (N) clips the state.
  Vec8 apply(const Vec8& u, double dt, double umax);

 private:
  double lag_s_;
  double ratio_;
  bool started_ = false;
  Vec8 in_ = Vec8::Zero();   // last input (N)
  Vec8 out_ = Vec8::Zero();  // last output as clipped (N)
};

}  // namespace auv
