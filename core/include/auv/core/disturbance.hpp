#pragma once
/// Sinusoidal disturbance τd(t)ᵢ = Aᵢ sin(ωᵢ t + φᵢ) (spec §1, body frame, N and N·m).
#include <array>

#include "auv/core/types.hpp"

namespace auv {

/// Parameters of the disturbance, one sinusoid per degree of freedom.
struct DisturbanceParams {
  Vec6 amplitude = Vec6::Zero();  ///< Aᵢ (N or N·m)
  Vec6 omega = Vec6::Zero();      ///< ωᵢ (rad/s)
  Vec6 phase = Vec6::Zero();      ///< φᵢ (rad); π/2 turns a sine into a cosine
};

/// The spec's default: [5 sin .1t, 5 cos .1t, 3 sin .05t, sin .1t, cos .1t, sin .1t].
DisturbanceParams default_disturbance();

/// Evaluates τd(t) with one sincos per distinct frequency (the plant calls it at every RK4 stage).
class Disturbance {
 public:
  /// Precomputes the distinct frequencies and the phase terms.
  explicit Disturbance(const DisturbanceParams& p = DisturbanceParams{});
  /// τd(t).
  Vec6 at(double t) const;
  /// τd at t and t + h/2 and t + h from one evaluation at t + h plus the previous end (t):
  /// the midpoint's sin/cos follow from the endpoints' by the half-angle identity, exactly.
  struct Span {
    Vec6 mid, end;  ///< τd(t + h/2), τd(t + h)
  };
  /// Needs the sin/cos state of t, kept in `state` (initialise with start()).
  struct PhaseState {
    std::array<double, kDof> s{}, c{};  ///< sin ωₖt, cos ωₖt per distinct frequency
    double h = -1.0;                    ///< step the half-angle factors below were made for
    std::array<double, kDof> half{};    ///< 2 cos(ωₖh/2)
  };
  /// The phase state at time t.
  PhaseState start(double t) const;
  /// Advances `state` from t to t + h and returns τd at the midpoint and the end.
  Span advance(PhaseState& state, double t, double h) const;
  /// The parameters it was built from.
  const DisturbanceParams& params() const { return params_; }

 private:
  DisturbanceParams params_;
  std::array<double, kDof> unique_omega_{};
  std::array<int, kDof> slot_{};  // dof → index into unique_omega_
  int unique_count_ = 0;
  Vec6 a_cos_phase_ = Vec6::Zero();  // Aᵢ cos φᵢ
  Vec6 a_sin_phase_ = Vec6::Zero();  // Aᵢ sin φᵢ
  Vec6 combine(const std::array<double, kDof>& s, const std::array<double, kDof>& c) const;
};

}  // namespace auv
