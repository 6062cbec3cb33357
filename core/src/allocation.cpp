#include "auv/core/allocation.hpp"

#include <algorithm>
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

SeparableMinMax::SeparableMinMax(const Mat68& b, const Mat82& null_basis) {
  group_of_.fill(-1);
  // Thrusters i and j belong together when some row of B involves both (union-find by relabelling).
  constexpr double kTol = 1e-12;
  std::array<int, kThrusters> label{};
  for (int i = 0; i < kThrusters; ++i) label[static_cast<std::size_t>(i)] = i;
  for (int r = 0; r < kDof; ++r) {
    int first = -1;
    for (int i = 0; i < kThrusters; ++i) {
      if (std::abs(b(r, i)) <= kTol) continue;
      if (first < 0) {
        first = i;
        continue;
      }
      const int from = label[static_cast<std::size_t>(i)], to = label[static_cast<std::size_t>(first)];
      for (auto& l : label)
        if (l == from) l = to;
    }
  }
  // Each group's share of the null space must be (at most) one direction, and together they must
  // span it: then the LP separates.
  int rank_sum = 0;
  std::array<bool, kThrusters> done{};
  for (int g = 0; g < kThrusters; ++g) {
    if (done[static_cast<std::size_t>(label[static_cast<std::size_t>(g)])]) continue;
    const int lab = label[static_cast<std::size_t>(g)];
    done[static_cast<std::size_t>(lab)] = true;
    Mat82 part = Mat82::Zero();
    for (int i = 0; i < kThrusters; ++i)
      if (label[static_cast<std::size_t>(i)] == lab) part.row(i) = null_basis.row(i);
    const Eigen::JacobiSVD<Mat82> svd(part, Eigen::ComputeFullV);
    const auto sv = svd.singularValues();
    if (sv(0) <= 1e-9) continue;                     // no freedom in this group
    if (sv(1) > 1e-9 * sv(0) || groups_ >= 2) return;  // two directions in one group: not separable
    directions_.col(groups_) = part * svd.matrixV().col(0);
    for (int i = 0; i < kThrusters; ++i)
      if (label[static_cast<std::size_t>(i)] == lab) group_of_[static_cast<std::size_t>(i)] = groups_;
    ++groups_;
    ++rank_sum;
  }
  valid_ = rank_sum == 2;
}

Vec8 SeparableMinMax::solve(const Vec8& u0) const {
  Vec8 u = u0;
  for (int g = 0; g < groups_; ++g) {
    const auto n = directions_.col(g);
    // max over the group of |aᵢ + nᵢz| at z
    auto worst = [&](double z) {
      double w = 0.0;
      for (int i = 0; i < kThrusters; ++i)
        if (group_of_[static_cast<std::size_t>(i)] == g) w = std::max(w, std::abs(u0(i) + n(i) * z));
      return w;
    };
    double best_z = 0.0, best = worst(0.0);
    // The convex piecewise-linear optimum sits where two of the lines ±(aᵢ + nᵢz) cross.
    for (int i = 0; i < kThrusters; ++i) {
      if (group_of_[static_cast<std::size_t>(i)] != g) continue;
      for (int j = i + 1; j < kThrusters; ++j) {
        if (group_of_[static_cast<std::size_t>(j)] != g) continue;
        for (const double sign : {1.0, -1.0}) {  // aᵢ + nᵢz = ±(aⱼ + nⱼz)
          const double den = n(i) - sign * n(j);
          if (std::abs(den) < 1e-15) continue;
          const double z = (sign * u0(j) - u0(i)) / den;
          const double w = worst(z);
          if (w < best) {
            best = w;
            best_z = z;
          }
        }
      }
    }
    u += best_z * n;
  }
  return u;
}

Allocator::Allocator(const Mat68& b, AllocationStrategy strategy) : b_(b), strategy_(strategy) {
  const Eigen::JacobiSVD<Mat68> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  min_singular_ = svd.singularValues().minCoeff();
  rebuild(b, svd);
}

void Allocator::rebuild(const Mat68& b_eff) {
  rebuild(b_eff, Eigen::JacobiSVD<Mat68>(b_eff, Eigen::ComputeFullU | Eigen::ComputeFullV));
}

void Allocator::rebuild(const Mat68& b_eff, const Eigen::JacobiSVD<Mat68>& svd) {
  // One factorisation for the guard, B⁺ and the null space: a moving ê (--active --fdi while it learns) refactors
  // every step. Every path builds from it, so Ê = 1 allocates bit for bit as no Ê does (the lockstep stack sets an
  // estimate at other steps than the offline run, and must still equal it byte for byte).
  unreachable_axes_ = 0;
  reachable_.setIdentity();
  pinv_ = svd.matrixV().leftCols<kDof>() * svd.singularValues().cwiseInverse().asDiagonal() *
          svd.matrixU().transpose();
  null_ = svd.matrixV().rightCols<2>();
  separable_ = SeparableMinMax(b_eff, null_);
}

bool Allocator::set_effectiveness(const std::optional<Vec8>& e_hat) {
  // Back to B: built once. A motion estimate found inconsistent hands no Ê every step from then on, and a full SVD
  // per step would redo the same B⁺ on the control thread.
  if (!e_hat) {
    if (weighted_) rebuild(b_);
    weighted_ = false;
    return true;
  }
  // An estimate that moved by less than 1e-4 changes nothing worth a refactorisation.
  if (weighted_ && e_hat->allFinite() && (*e_hat - last_e_).cwiseAbs().maxCoeff() < 1e-4)
    return unreachable_axes_ == 0;
  if (!e_hat->allFinite()) {
    if (weighted_) rebuild(b_);
    weighted_ = false;
    return false;
  }
  weighted_ = true;
  last_e_ = *e_hat;
  const Mat68 b_eff = b_ * e_hat->asDiagonal();
  const Eigen::JacobiSVD<Mat68> svd(b_eff, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  if (sigma.minCoeff() >= kMinAuthority * min_singular_) {
    rebuild(b_eff, svd);
    return true;
  }
  // The rank guard: keep the directions the thrusters can still push along, give the others up.
  pinv_.setZero();
  reachable_.setZero();
  unreachable_axes_ = 0;
  for (int k = 0; k < kDof; ++k) {
    const Vec6 u = svd.matrixU().col(k);
    if (sigma(k) >= kMinAuthority * min_singular_) {
      pinv_ += svd.matrixV().col(k) * u.transpose() / sigma(k);
      reachable_ += u * u.transpose();
    } else {
      for (int i = 0; i < kDof; ++i)
        if (std::abs(u(i)) >= kUnreachableAxisComponent) unreachable_axes_ |= static_cast<std::uint8_t>(1u << i);
    }
  }
  return false;
}

Vec8 Allocator::minmax(const Vec6& tau) const {
  return separable_.valid() ? separable_.solve(pinv_ * tau) : minmax_allocate(pinv_, null_, tau);
}

Vec8 Allocator::allocate(const Vec6& tau) const {
  // Given-up directions: the least-squares command on the rest (min-max needs the full rank's null space).
  if (unreachable_axes_ != 0) return pinv_ * tau;
  switch (strategy_) {
    case AllocationStrategy::kPseudoInverse:
      return pinv_ * tau;
    case AllocationStrategy::kMinMax:
      return minmax(tau);
    case AllocationStrategy::kScaled: {
      // Min-max has the least peak for Bu = τ, and the peak is linear in τ's scale: umax/peak is the largest
      // share of τ, in its own direction, that any u within ±umax delivers.
      const Vec8 u = minmax(tau);
      const double peak = u.cwiseAbs().maxCoeff();
      return peak > umax_ ? Vec8(u * (umax_ / peak)) : u;
    }
    case AllocationStrategy::kPrioritized:
      return prioritized(tau);
  }
  return pinv_ * tau;
}

bool Allocator::judges(const Vec6& tau) const {
  return unreachable_axes_ == 0 && std::isfinite(umax_) && tau.allFinite();
}

bool Allocator::fits(const Vec6& tau) const { return !judges(tau) || deliverable(tau); }

ShortAxes Allocator::short_axes(const Vec6& tau) const {
  ShortAxes v;
  if (!judges(tau)) return v;
  // Each level in full beside the levels kept before it, or not at all: with weak vertical thrusters depth taking
  // the whole ring would leave roll and pitch nothing, and they would be named though they alone fit.
  Vec6 kept = Vec6::Zero();
  for (const auto& level : kPriorityLevels) {
    Vec6 part = Vec6::Zero();
    std::uint8_t bits = 0;
    for (int i = 0; i < kDof; ++i)
      if (level[static_cast<std::size_t>(i)] && tau(i) != 0.0) {
        part(i) = tau(i);
        bits |= static_cast<std::uint8_t>(1u << i);
      }
    if (bits == 0) continue;
    if (deliverable(kept + part)) {
      kept += part;
      continue;
    }
    v.beside |= bits;
    if (!deliverable(part)) v.alone |= bits;
  }
  return v;
}

Vec8 Allocator::prioritized(const Vec6& tau) const {
  const Vec8 u_all = minmax(tau);
  if (u_all.cwiseAbs().maxCoeff() <= umax_) return u_all;
  // Level by level, most important first, each level gets the largest share s ∈ [0, 1] of its demand that fits
  // beside what the levels before it kept. The least peak of Bu = kept + s·part is convex in s (an LP's value in
  // its right-hand side) and fits at s = 0, so the s that fit form [0, s*], and bisection finds s* to 2⁻²⁴.
  // A level cut short does not stop the next: on ODIN the horizontal four may have room the vertical four lack.
  constexpr int kBisections = 24;
  Vec6 kept = Vec6::Zero();
  Vec8 best = Vec8::Zero();
  for (const auto& level : kPriorityLevels) {
    Vec6 part = Vec6::Zero();
    for (int i = 0; i < kDof; ++i)
      if (level[static_cast<std::size_t>(i)]) part(i) = tau(i);
    if (part.isZero()) continue;
    const Vec8 u_full = minmax(kept + part);
    if (u_full.cwiseAbs().maxCoeff() <= umax_) {
      kept += part;
      best = u_full;
      continue;
    }
    double fits = 0.0, exceeds = 1.0;
    for (int k = 0; k < kBisections; ++k) {
      const double share = 0.5 * (fits + exceeds);
      const Vec8 u = minmax(kept + share * part);
      if (u.cwiseAbs().maxCoeff() <= umax_) {
        fits = share;
        best = u;
      } else {
        exceeds = share;
      }
    }
    kept += fits * part;
  }
  return best;
}

}  // namespace auv
