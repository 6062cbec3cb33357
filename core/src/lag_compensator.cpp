#include "auv/core/lag_compensator.hpp"

namespace auv {

Vec8 LagCompensator::apply(const Vec8& u, double dt, double umax) {
  if (!(lag_s_ > 0.0) || !(dt > 0.0) || !u.allFinite()) return u;  // a non-finite command never enters the state
  if (!started_) {  // as if it had been commanded for ever: y = x, no derivative kick
    in_ = u;
    out_ = u.cwiseMax(-umax).cwiseMin(umax);
    started_ = true;
  }
  // Tustin, s = (2/dt)(z − 1)/(z + 1): (2ατ + dt) y_k = (2τ + dt) x_k − (2τ − dt) x_{k−1} − (dt − 2ατ) y_{k−1}.
  const double tau = lag_s_, a_tau = ratio_ * lag_s_;
  const Vec8 y = ((2.0 * tau + dt) * u - (2.0 * tau - dt) * in_ - (dt - 2.0 * a_tau) * out_) / (2.0 * a_tau + dt);
  in_ = u;
  out_ = y.cwiseMax(-umax).cwiseMin(umax);
  return y;
}

}  // namespace auv
