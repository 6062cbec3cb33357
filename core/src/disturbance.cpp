#include "auv/core/disturbance.hpp"

#include <cmath>

#include "auv/core/angles.hpp"

namespace auv {

DisturbanceParams default_disturbance() {
  DisturbanceParams p;
  p.amplitude << 5.0, 5.0, 3.0, 1.0, 1.0, 1.0;
  p.omega << 0.1, 0.1, 0.05, 0.1, 0.1, 0.1;
  p.phase << 0.0, kPi / 2.0, 0.0, 0.0, kPi / 2.0, 0.0;
  return p;
}

Disturbance::Disturbance(const DisturbanceParams& p) : params_(p) {
  for (int i = 0; i < kDof; ++i) {
    int slot = -1;
    for (int k = 0; k < unique_count_; ++k)
      if (unique_omega_[static_cast<std::size_t>(k)] == p.omega(i)) slot = k;
    if (slot < 0) {
      slot = unique_count_++;
      unique_omega_[static_cast<std::size_t>(slot)] = p.omega(i);
    }
    slot_[static_cast<std::size_t>(i)] = slot;
    a_cos_phase_(i) = p.amplitude(i) * std::cos(p.phase(i));
    a_sin_phase_(i) = p.amplitude(i) * std::sin(p.phase(i));
  }
}

Vec6 Disturbance::combine(const std::array<double, kDof>& s, const std::array<double, kDof>& c) const {
  Vec6 tau;
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(slot_[static_cast<std::size_t>(i)]);
    // A sin(ωt + φ) = A cos φ · sin ωt + A sin φ · cos ωt
    tau(i) = a_cos_phase_(i) * s[k] + a_sin_phase_(i) * c[k];
  }
  return tau;
}

Disturbance::PhaseState Disturbance::start(double t) const {
  PhaseState st;
  for (int k = 0; k < unique_count_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    st.s[kk] = std::sin(unique_omega_[kk] * t);
    st.c[kk] = std::cos(unique_omega_[kk] * t);
  }
  return st;
}

Disturbance::Span Disturbance::advance(PhaseState& st, double t, double h) const {
  std::array<double, kDof> sm{}, cm{};
  if (h != st.h) {
    for (int k = 0; k < unique_count_; ++k)
      st.half[static_cast<std::size_t>(k)] = 2.0 * std::cos(0.5 * unique_omega_[static_cast<std::size_t>(k)] * h);
    st.h = h;
  }
  for (int k = 0; k < unique_count_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double w = unique_omega_[kk];
    const double s1 = std::sin(w * (t + h)), c1 = std::cos(w * (t + h));
    // sin((a+b)/2) = (sin a + sin b) / (2 cos((b−a)/2)), likewise for cos.
    const double half = st.half[kk];
    sm[kk] = (st.s[kk] + s1) / half;
    cm[kk] = (st.c[kk] + c1) / half;
    st.s[kk] = s1;
    st.c[kk] = c1;
  }
  return {combine(sm, cm), combine(st.s, st.c)};
}

Vec6 Disturbance::at(double t) const {
  std::array<double, kDof> s{}, c{};
  for (int k = 0; k < unique_count_; ++k) {
    const double arg = unique_omega_[static_cast<std::size_t>(k)] * t;
    s[static_cast<std::size_t>(k)] = std::sin(arg);
    c[static_cast<std::size_t>(k)] = std::cos(arg);
  }
  return combine(s, c);
}

}  // namespace auv
