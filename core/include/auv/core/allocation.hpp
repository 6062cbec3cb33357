#pragma once
/// Control allocation τu → u (spec §2): the paper's B⁺, the [project] min-max (ℓ∞) allocation, and two
/// [project] saturation-aware allocations for a demand beyond what the thrusters can give.
#include <array>
#include <limits>
#include <optional>

#include <Eigen/SVD>

#include "auv/core/types.hpp"

namespace auv {

/// How τu is spread over the thrusters.
enum class AllocationStrategy : std::uint8_t {
  kPseudoInverse,  ///< u = B⁺τ, minimum ‖u‖₂ (the paper's passive FTC)
  kMinMax,         ///< [project] u minimising max|uᵢ| subject to Bu = τ: lasts longest under uniform loss
  kScaled,         ///< [project] min-max, scaled down to ±umax when it exceeds it: Bu = sτ, τ's direction kept
  kPrioritized,    ///< [project] kPriorityLevels in turn: each gets the largest share of its demand that still
                   ///< fits within ±umax beside the levels before it
};

/// kPrioritized's levels, most important first: depth (heave), then roll and pitch (upright), then yaw, then
/// surge and sway (progress along the path). true: the axis (x, y, z, φ, θ, ψ) belongs to the level.
inline constexpr std::array<std::array<bool, kDof>, 4> kPriorityLevels{{{false, false, true, false, false, false},
                                                                         {false, false, false, true, true, false},
                                                                         {false, false, false, false, false, true},
                                                                         {true, true, false, false, false, false}}};

/// Whether a strategy solves min-max when the demand fits (kMinMax and the saturation-aware two).
constexpr bool uses_minmax(AllocationStrategy s) { return s != AllocationStrategy::kPseudoInverse; }

/// The rank guard's threshold: a singular value of BÊ below this share of B's least one is authority the
/// thrusters no longer have (T1 and T2 dead: exactly none), and its wrench direction is given up.
inline constexpr double kMinAuthority = 0.1;
/// A given-up wrench direction marks axis i unreachable when its component i is at least this (the direction is a
/// unit vector, so one of its six components is always at least 1/√6 ≈ 0.41).
inline constexpr double kUnreachableAxisComponent = 0.3;

/// The authority check's verdict on one τ (bit i: x, y, z, φ, θ, ψ; Allocator::short_axes).
struct ShortAxes {
  /// The kPriorityLevels no u within ±umax delivers in full beside the more important levels that fit: the
  /// reference is unreachable there.
  std::uint8_t beside = 0;
  /// Of those, the levels no u within ±umax delivers even alone: lost whatever the other axes give way.
  std::uint8_t alone = 0;
};

/// Null-space basis of a full-row-rank B (8×2 for ODIN's 6×8 B).
using Mat82 = Eigen::Matrix<double, kThrusters, 2>;

/// Solves min_u max|uᵢ| s.t. Bu = τ exactly, for a B whose null space is two-dimensional: the LP
/// in (z, t) with u = B⁺τ + Nz has its optimum at a vertex where three of the 16 constraints
/// ±uᵢ ≤ t are active, so every such vertex is tried (560, fixed size, no allocation).
Vec8 minmax_allocate(const Mat86& b_pinv, const Mat82& null_basis, const Vec6& tau);

/// Min-max allocation for a B whose thrusters split into groups that share no row of B, each group
/// with a one-dimensional null space (ODIN: the horizontal and the vertical four). The 2-D LP then
/// separates into 1-D problems min_z max_i |aᵢ + nᵢz|, solved exactly by trying every crossing of
/// two of the lines ±(aᵢ + nᵢz): a few dozen flops instead of 560 3×3 solves.
class SeparableMinMax {
 public:
  /// An unusable solver (valid() is false).
  SeparableMinMax() { group_of_.fill(-1); }
  /// Analyses B's structure; valid() tells whether it separates.
  SeparableMinMax(const Mat68& b, const Mat82& null_basis);
  /// True when B separates as described (else use minmax_allocate).
  bool valid() const { return valid_; }
  /// The min-max u with Bu = τ, from the minimum-norm u0 = B⁺τ.
  Vec8 solve(const Vec8& u0) const;

 private:
  bool valid_ = false;
  int groups_ = 0;
  std::array<int, kThrusters> group_of_{};  // −1: thruster not in any group with freedom
  Eigen::Matrix<double, kThrusters, 2> directions_ = Eigen::Matrix<double, kThrusters, 2>::Zero();  // n per group
};

/// A right inverse with its strategy, optionally weighted by an effectiveness estimate Ê.
class Allocator {
 public:
  /// Builds the allocator for B (full row rank, nullity 2).
  explicit Allocator(const Mat68& b, AllocationStrategy strategy = AllocationStrategy::kPseudoInverse);
  /// Chooses the strategy.
  void set_strategy(AllocationStrategy s) { strategy_ = s; }
  /// The strategy in use.
  AllocationStrategy strategy() const { return strategy_; }
  /// The command limit the saturation-aware strategies keep within (N); unlimited until set.
  void set_limit(double umax_n) { umax_ = umax_n; }
  /// Allocates with B Ê in place of B. When Ê leaves a wrench direction without authority (a singular value of BÊ
  /// below kMinAuthority of B's least: T1 and T2 dead together, say), the rank guard allocates with BÊ's truncated
  /// pseudo-inverse instead: that direction is given up (unreachable_axes(), reachable()), every other one is still
  /// delivered exactly, and no command grows without bound toward what cannot be done. Returns false then, and
  /// for a non-finite Ê (which keeps plain B).
  bool set_effectiveness(const std::optional<Vec8>& e_hat);
  /// The axes (bit i: x, y, z, φ, θ, ψ) of the wrench directions the rank guard gave up; 0 when none.
  std::uint8_t unreachable_axes() const { return unreachable_axes_; }
  /// The projector onto the wrench directions still reachable (the identity unless the rank guard gave some up).
  const Mat6& reachable() const { return reachable_; }
  /// True when an effectiveness estimate is in use.
  bool weighted() const { return weighted_; }
  /// u such that (B Ê) u = τ (N); the saturation-aware strategies give up part of τ (see AllocationStrategy)
  /// rather than exceed the limit.
  Vec8 allocate(const Vec6& tau) const;
  /// The authority check: the axes of τ that no u within ±umax delivers with B Ê. The kPriorityLevels are tried most
  /// important first: a level that fits in full beside the ones kept is kept, one that does not is short and skipped
  /// (so a level is not named only because an earlier one took its authority). Nothing is short when τ fits, when no
  /// limit is set, or while the rank guard allocates (it declares its own axes).
  ShortAxes short_axes(const Vec6& tau) const;
  /// True when some u within ±umax delivers τ with B Ê (one min-max), or when short_axes has no verdict.
  bool fits(const Vec6& tau) const;
  /// B.
  const Mat68& b() const { return b_; }
  /// The right inverse in use ((BÊ)⁺ or B⁺).
  const Mat86& inverse() const { return pinv_; }

 private:
  void rebuild(const Mat68& b_eff);
  /// rebuild from b_eff's full SVD, already computed: B⁺ = V Σ⁻¹ Uᵀ and null(B) = V's last two columns.
  void rebuild(const Mat68& b_eff, const Eigen::JacobiSVD<Mat68>& svd);
  /// The min-max u with (BÊ)u = τ.
  Vec8 minmax(const Vec6& tau) const;
  /// kPrioritized.
  Vec8 prioritized(const Vec6& tau) const;
  /// Whether the authority check has a verdict on τ: a limit is set, τ is finite, and the rank guard is not allocating.
  bool judges(const Vec6& tau) const;
  /// Whether some u within ±umax delivers τ with B Ê (the least peak, min-max's, is within it).
  bool deliverable(const Vec6& tau) const { return minmax(tau).cwiseAbs().maxCoeff() <= umax_; }
  Mat68 b_;
  Mat86 pinv_;
  Mat82 null_;
  SeparableMinMax separable_;
  AllocationStrategy strategy_;
  bool weighted_ = false;
  Vec8 last_e_ = Vec8::Ones();  // Ê of the last rebuild: tiny changes do not refactor B
  double umax_ = std::numeric_limits<double>::infinity();
  double min_singular_ = 0.0;            // B's least singular value
  std::uint8_t unreachable_axes_ = 0;    // the rank guard's verdict (0: full rank, pinv_ is (BÊ)⁺)
  Mat6 reachable_ = Mat6::Identity();
};

/// An orthonormal basis of the null space of B (8×2); B must have rank 6.
Mat82 null_space_basis(const Mat68& b);

}  // namespace auv
