#include "auv/core/allocation.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "auv/core/thrusters.hpp"

namespace auv {

Mat82 null_space_basis(const Mat68& b) {
  // Full SVD of Bᵀ (8×6): the last two columns of U span the null space of B.
  Eigen::JacobiSVD<Eigen::Matrix<double, kThrusters, kDof>> svd(b.transpose(), Eigen::ComputeFullU);
  return svd.matrixU().rightCols<2>();
}

Vec8 minmax_allocate(const Mat86& b_pinv, const Mat82& n, const Vec6& tau) {
  const Vec8 u0 = b_pinv * tau;
  // Constraint k (0..15): sign·(u0ᵢ + Nᵢz) − t ≤ 0 with i = k/2, sign = ±1.
  double best_t = u0.cwiseAbs().maxCoeff();  // z = 0 is feasible: an upper bound
  Eigen::Vector2d best_z = Eigen::Vector2d::Zero();
  constexpr int kC = 2 * kThrusters;
  auto row = [&](int k, double& a0, double& a1, double& rhs) {
    const int i = k / 2;
    const double sg = (k % 2 == 0) ? 1.0 : -1.0;
    a0 = sg * n(i, 0);
    a1 = sg * n(i, 1);
    rhs = -sg * u0(i);  // sg·N z − t = −sg·u0
  };
  for (int p = 0; p < kC; ++p) {
    for (int q = p + 1; q < kC; ++q) {
      for (int r = q + 1; r < kC; ++r) {
        Eigen::Matrix3d a;
        Eigen::Vector3d rhs;
        row(p, a(0, 0), a(0, 1), rhs(0));
        row(q, a(1, 0), a(1, 1), rhs(1));
        row(r, a(2, 0), a(2, 1), rhs(2));
        a(0, 2) = a(1, 2) = a(2, 2) = -1.0;
        const double det = a.determinant();
        if (std::abs(det) < 1e-12) continue;
        const Eigen::Vector3d x = a.inverse() * rhs;
        const double t = x(2);
        if (!(t < best_t - 1e-12)) continue;
        const Vec8 u = u0 + n * x.head<2>();
        if (u.cwiseAbs().maxCoeff() <= t + 1e-9) {
          best_t = t;
          best_z = x.head<2>();
        }
      }
    }
  }
  return u0 + n * best_z;
}

Allocator::Allocator(const Mat68& b, AllocationStrategy strategy) : b_(b), strategy_(strategy) { rebuild(b); }

void Allocator::rebuild(const Mat68& b_eff) {
  pinv_ = pseudo_inverse(b_eff);
  null_ = null_space_basis(b_eff);
}

bool Allocator::set_effectiveness(const std::optional<Vec8>& e_hat) {
  if (!e_hat) {
    weighted_ = false;
    rebuild(b_);
    return true;
  }
  const Mat68 b_eff = b_ * e_hat->asDiagonal();
  const Eigen::FullPivLU<Mat6> lu(b_eff * b_eff.transpose());
  if (!e_hat->allFinite() || lu.rank() < kDof || std::abs(lu.determinant()) < 1e-9) {
    weighted_ = false;
    rebuild(b_);
    return false;
  }
  weighted_ = true;
  rebuild(b_eff);
  return true;
}

Vec8 Allocator::allocate(const Vec6& tau) const {
  if (strategy_ == AllocationStrategy::kMinMax) return minmax_allocate(pinv_, null_, tau);
  return pinv_ * tau;
}

}  // namespace auv
