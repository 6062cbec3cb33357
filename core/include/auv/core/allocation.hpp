#pragma once
/// Control allocation τu → u (spec §2): the paper's B⁺ and the [project] min-max (ℓ∞) allocation.
#include <optional>

#include "auv/core/types.hpp"

namespace auv {

/// How τu is spread over the thrusters.
enum class AllocationStrategy : std::uint8_t {
  kPseudoInverse,  ///< u = B⁺τ, minimum ‖u‖₂ (the paper's passive FTC)
  kMinMax,         ///< [project] u minimising max|uᵢ| subject to Bu = τ: lasts longest under uniform loss
};

/// Null-space basis of a full-row-rank B (8×2 for ODIN's 6×8 B).
using Mat82 = Eigen::Matrix<double, kThrusters, 2>;

/// Solves min_u max|uᵢ| s.t. Bu = τ exactly, for a B whose null space is two-dimensional: the LP
/// in (z, t) with u = B⁺τ + Nz has its optimum at a vertex where three of the 16 constraints
/// ±uᵢ ≤ t are active, so every such vertex is tried (560, fixed size, no allocation).
Vec8 minmax_allocate(const Mat86& b_pinv, const Mat82& null_basis, const Vec6& tau);

/// A right inverse with its strategy, optionally weighted by an effectiveness estimate Ê.
class Allocator {
 public:
  /// Builds the allocator for B (full row rank, nullity 2).
  explicit Allocator(const Mat68& b, AllocationStrategy strategy = AllocationStrategy::kPseudoInverse);
  /// Chooses the strategy.
  void set_strategy(AllocationStrategy s) { strategy_ = s; }
  /// The strategy in use.
  AllocationStrategy strategy() const { return strategy_; }
  /// Allocates with B Ê in place of B; returns false (and keeps plain B) when BÊ loses rank.
  bool set_effectiveness(const std::optional<Vec8>& e_hat);
  /// True when an effectiveness estimate is in use.
  bool weighted() const { return weighted_; }
  /// u such that (B Ê) u = τ (N).
  Vec8 allocate(const Vec6& tau) const;
  /// B.
  const Mat68& b() const { return b_; }
  /// The right inverse in use ((BÊ)⁺ or B⁺).
  const Mat86& inverse() const { return pinv_; }

 private:
  void rebuild(const Mat68& b_eff);
  Mat68 b_;
  Mat86 pinv_;
  Mat82 null_;
  AllocationStrategy strategy_;
  bool weighted_ = false;
};

/// An orthonormal basis of the null space of B (8×2); B must have rank 6.
Mat82 null_space_basis(const Mat68& b);

}  // namespace auv
