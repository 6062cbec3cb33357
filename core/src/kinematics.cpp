#include "auv/core/kinematics.hpp"

#include <cmath>

namespace auv {

EulerTrig::EulerTrig(const Vec6& eta)
    : cphi(std::cos(eta(3))), sphi(std::sin(eta(3))), cth(std::cos(eta(4))), sth(std::sin(eta(4))),
      cpsi(std::cos(eta(5))), spsi(std::sin(eta(5))) {}

EulerTrig EulerTrig::shifted(const Vec3& d) const {
  EulerTrig r;
  const double* c0[3] = {&cphi, &cth, &cpsi};
  const double* s0[3] = {&sphi, &sth, &spsi};
  double* c1[3] = {&r.cphi, &r.cth, &r.cpsi};
  double* s1[3] = {&r.sphi, &r.sth, &r.spsi};
  for (int i = 0; i < 3; ++i) {
    const double x = d(i);
    double sd, cd;
    if (std::abs(x) <= kSmallAngleShift) {
      // |x| ≤ 2e-3: the next series terms (x⁷/5040, x⁸/40320) are below 1e-22.
      const double x2 = x * x;
      sd = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0));
      cd = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0));
    } else {
      sd = std::sin(x);
      cd = std::cos(x);
    }
    *s1[i] = *s0[i] * cd + *c0[i] * sd;
    *c1[i] = *c0[i] * cd - *s0[i] * sd;
  }
  return r;
}

namespace {

using Trig = EulerTrig;

Mat3 rotation(const Trig& c) {
  Mat3 j1;
  j1 << c.cpsi * c.cth, -c.spsi * c.cphi + c.cpsi * c.sth * c.sphi, c.spsi * c.sphi + c.cpsi * c.cphi * c.sth,
      c.spsi * c.cth, c.cpsi * c.cphi + c.spsi * c.sth * c.sphi, -c.cpsi * c.sphi + c.spsi * c.cphi * c.sth,
      -c.sth, c.cth * c.sphi, c.cth * c.cphi;
  return j1;
}

Mat3 euler_rate_matrix(const Trig& c) {
  const double tth = c.sth / c.cth;
  Mat3 j2;
  j2 << 1.0, c.sphi * tth, c.cphi * tth,
      0.0, c.cphi, -c.sphi,
      0.0, c.sphi / c.cth, c.cphi / c.cth;
  return j2;
}

}  // namespace

bool attitude_is_regular(const Vec6& eta) {
  return std::isfinite(eta(4)) && std::abs(std::cos(eta(4))) >= kMinCosPitch;
}

Mat6 kinematics_matrix(const Vec6& eta) { return kinematics_matrix(EulerTrig(eta)); }

Mat6 kinematics_matrix(const EulerTrig& c) {
  Mat6 j = Mat6::Zero();
  j.topLeftCorner<3, 3>() = rotation(c);
  j.bottomRightCorner<3, 3>() = euler_rate_matrix(c);
  return j;
}

Mat6 kinematics_matrix_inverse(const Vec6& eta) { return kinematics_matrix_inverse(EulerTrig(eta)); }

Mat6 kinematics_matrix_inverse(const EulerTrig& c) {
  Mat6 ji = Mat6::Zero();
  ji.topLeftCorner<3, 3>() = rotation(c).transpose();
  Mat3 j2i;
  j2i << 1.0, 0.0, -c.sth,
      0.0, c.cphi, c.cth * c.sphi,
      0.0, -c.sphi, c.cth * c.cphi;
  ji.bottomRightCorner<3, 3>() = j2i;
  return ji;
}

Mat6 kinematics_matrix_derivative(const Vec6& eta, const Vec6& nu) {
  return kinematics_matrix_derivative(EulerTrig(eta), nu);
}

Mat6 kinematics_matrix_derivative(const EulerTrig& c, const Vec6& nu) {
  const Vec3 w = nu.tail<3>();
  Mat3 skew;
  skew << 0.0, -w(2), w(1),
      w(2), 0.0, -w(0),
      -w(1), w(0), 0.0;
  const Mat3 j2 = euler_rate_matrix(c);
  const Vec3 euler_rate = j2 * w;
  const double dphi = euler_rate(0);
  const double dth = euler_rate(1);
  const double tth = c.sth / c.cth;
  const double sec2 = 1.0 / (c.cth * c.cth);
  Mat3 dj2;
  dj2 << 0.0, c.cphi * tth * dphi + c.sphi * sec2 * dth, -c.sphi * tth * dphi + c.cphi * sec2 * dth,
      0.0, -c.sphi * dphi, -c.cphi * dphi,
      0.0, c.cphi / c.cth * dphi + c.sphi * c.sth * sec2 * dth, -c.sphi / c.cth * dphi + c.cphi * c.sth * sec2 * dth;
  Mat6 jd = Mat6::Zero();
  jd.topLeftCorner<3, 3>() = rotation(c) * skew;
  jd.bottomRightCorner<3, 3>() = dj2;
  return jd;
}

Vec6 pose_rate(const Vec6& eta, const Vec6& nu) { return pose_rate(EulerTrig(eta), nu); }

Vec6 pose_rate(const EulerTrig& c, const Vec6& nu) {
  Vec6 d;
  d.head<3>() = rotation(c) * nu.head<3>();
  const double tth = c.sth / c.cth;
  const double p = nu(3), q = nu(4), r = nu(5);
  d(3) = p + (c.sphi * q + c.cphi * r) * tth;
  d(4) = c.cphi * q - c.sphi * r;
  d(5) = (c.sphi * q + c.cphi * r) / c.cth;
  return d;
}

}  // namespace auv
