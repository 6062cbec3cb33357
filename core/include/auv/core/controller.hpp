#pragma once
/// APISM-FTC: adaptive PI sliding mode with an RBF estimate of the lumped uncertainty (spec §3).
#include <array>
#include <cstdint>
#include <optional>

#include "auv/core/allocation.hpp"
#include "auv/core/lag_compensator.hpp"
#include "auv/core/motion_fdi.hpp"
#include "auv/core/rbf.hpp"
#include "auv/core/reference.hpp"
#include "auv/core/rigid_body.hpp"
#include "auv/core/thrusters.hpp"

namespace auv {

/// Which law runs. The last three are baselines to compare APISM-FTC against (issue 12): the same
/// interface, configuration, allocation and saturation, so each runs offline and over DDS unchanged.
enum class ControllerMode : std::uint8_t {
  kApismPaper,  ///< the paper's law exactly (20): τ1+τ2+τ3+τ4, no project switches
  kApism,       ///< [project] the paper's law plus the reaching term τ5 = −M̄K3⁻¹Ks s (default)
  kApismNoRbf,  ///< [baseline] the paper's law without its RBF network: τ1+τ2+τ3 (τ4 = 0, Ŵ, Ĥ, ĉ, b̂ frozen)
  kSmc,         ///< [baseline] classic sliding mode with a fixed gain and a boundary layer (SmcParams)
  kPid,         ///< [baseline] PID on the pose error with anti-windup and restoring compensation (PidParams)
};

/// [baseline] PID on the earth-frame pose error η̃ with computed torque on the nominal model:
/// a = η̈d − 3ω(Jν − η̇d) − 3ω²η̃ − ω³∫η̃ (each axis's error with a triple pole at −ω),
/// τ = M̄J⁻¹(a − J̇ν) + C̄(ν)ν + D̄(ν)ν + ḡ(η). Anti-windup: ∫η̃ integrates only while no thruster is clipped or
/// while that axis's error shrinks it, and ω³|∫η̃| never exceeds max_integral_accel (the trim it may hold).
struct PidParams {
  Vec6 omega = (Vec6() << 1.0, 1.0, 1.0, 2.0, 2.0, 2.0).finished();  ///< ω, bandwidth per axis (rad/s)
  /// Bound of ω³|∫η̃| (m/s², rad/s²): ODIN's 125 N trim error needs 0.67 m/s² in heave.
  Vec6 max_integral_accel = (Vec6() << 1.0, 1.0, 1.0, 5.0, 5.0, 5.0).finished();
};

/// [baseline] classic sliding mode (Slotine): ν_r = J⁻¹(η̇d − Λη̃), s = ν − ν_r,
/// τ = M̄ν̇_r + C̄(ν)ν + D̄(ν)ν + ḡ(η) − M̄K sat(s/φ), sat clipping each axis to [−1, 1] (the boundary layer).
struct SmcParams {
  Vec6 lambda = (Vec6() << 1, 1, 1, 3, 3, 3).finished();                  ///< Λ (1/s)
  /// K, switching acceleration (m/s², rad/s²): above ODIN's 125 N trim error (0.67 m/s² in heave) and the model's.
  Vec6 gain = (Vec6() << 1.5, 1.5, 1.5, 5.0, 5.0, 5.0).finished();
  Vec6 boundary = (Vec6() << 0.05, 0.05, 0.05, 0.05, 0.05, 0.05).finished();  ///< φ, layer half width of s (m/s, rad/s)
};

/// Gains and switches of the controller (Table 1 defaults).
struct ApismParams {
  ControllerMode mode = ControllerMode::kApism;  ///< law variant
  Vec6 k1 = (Vec6() << 1, 1, 1, 3, 3, 3).finished();                 ///< K1 (1/s)
  Vec6 k2 = (Vec6() << 0.01, 0.01, 0.01, 0.5, 0.5, 0.5).finished();  ///< K2 (1/s²)
  Vec6 k3 = (Vec6() << 0.5, 0.5, 0.5, 0.25, 0.25, 0.25).finished();  ///< K3 (s)
  std::array<double, 5> alpha{1.0, 1.0, 0.5, 0.5, 0.001};            ///< α1..α5 of (25)–(26)
  Vec6 ks = Vec6::Ones();          ///< [project] reaching gain Ks (1/s), apism mode only
  double boundary_layer = 0.0;     ///< [project] δ: Ξᵀ/max(‖Ξ‖, δ); 0 = off (paper)
  double leakage = 0.0;            ///< [project] σ: β̂̇ = α5(‖Ξ‖ − σβ̂); 0 = off (paper)
  double min_width = 0.05;         ///< [project] projection floor of b̂j
  std::uint64_t seed = 1;          ///< seed of Ŵ, Ĥ's initial values
  double initial_weight_max = 0.1; ///< Ŵ, Ĥ uniform in [0, this]
  double umax_n = kDefaultUmaxN;   ///< the controller clips its own command at ±umax (N); controller_params() sets it from thrusters.umax_n
  bool active_allocation = false;  ///< [project] allocate with (BÊ)⁺ from thruster telemetry (off: passive, paper)
  double estimator_time_constant_s = 0.2;  ///< [project] Ê filter time constant (s)
  /// [project] active FTC: stop integrating and adapting on the short axes no command delivers even alone.
  bool give_up_lost_axes = true;
  DitherParams dither{};  ///< [project] null-space dither added to every command (off); controller_params() sets it from fdi
  LagCompensationParams lag_compensation{};  ///< [project] lead-lag on each command against the thrusters' lag (off)
  /// The thrusters' lag it compensates (s); controller_params() sets it from thrusters.lag_s.
  double thrust_lag_s = 0.0;
  PidParams pid;  ///< mode pid only
  SmcParams smc;  ///< mode smc only
};

/// Why a step produced no usable command.
enum class ControlStatus : std::uint8_t {
  kOk,                ///< command valid
  kNonFiniteInput,    ///< state or reference held NaN/Inf: zero thrust commanded
  kSingularAttitude,  ///< |cos θ| below kMinCosPitch: J⁻¹ undefined, zero thrust commanded
  kNonFiniteOutput,   ///< the law produced NaN/Inf (diverged): zero thrust, adaptation frozen
  kNoFreshState,      ///< (set by the controller process) no fresh state for too long: zero thrust
};

/// Everything one step computed (for the command topic, the status topic and the run folder).
struct ControlOutput {
  ControlStatus status = ControlStatus::kOk;  ///< kOk or the reason for zero thrust
  Vec6 eta_err = Vec6::Zero();   ///< η̃ = η − ηd, angles wrapped (m, rad)
  Vec6 nu_c = Vec6::Zero();      ///< virtual velocity ν_c (12) (body)
  Vec6 nu_c_dot = Vec6::Zero();  ///< its analytic derivative
  Vec6 nu_err = Vec6::Zero();    ///< ν̃ = ν − ν_c (13)
  Vec6 s = Vec6::Zero();         ///< sliding variable (14)
  Vec6 tau_model = Vec6::Zero();  ///< τ1, model compensation
  Vec6 tau_pi = Vec6::Zero();     ///< τ2
  Vec6 tau_switch = Vec6::Zero(); ///< τ3, adaptive switching term
  Vec6 tau_nn = Vec6::Zero();     ///< τ4 = −f̂
  Vec6 tau_reach = Vec6::Zero();  ///< τ5 [project], zero in apism-paper mode
  Vec6 tau = Vec6::Zero();        ///< τu = Σ, the requested generalized force (body, N and N·m)
  Vec8 u_raw = Vec8::Zero();      ///< allocated thrust before clipping (N)
  Vec8 u = Vec8::Zero();          ///< the command, clipped to ±umax (N)
  std::array<bool, kThrusters> clipped{};  ///< thrusters whose command was clipped
  double beta_hat = 0.0;          ///< β̂ after this step
  double xi_norm = 0.0;           ///< ‖Ξ‖
  /// Axes (bit i: x, y, z, φ, θ, ψ) the rank guard gave up: with Ê the thrusters cannot push along them, so the
  /// reference is unreachable there (Allocator::set_effectiveness); 0 when every axis is reachable.
  std::uint8_t unreachable_axes = 0;
  /// Axes the thrusters lack the authority for: once τ has been beyond them (Allocator::fits) for kShortDeclareS on
  /// end, Allocator::short_axes of τ, named again every kShortDeclareS, until τ fits for kShortClearS. The
  /// reference is unreachable there, though every command stays within ±umax; 0: none.
  std::uint8_t short_axes = 0;
  /// Of the short axes, those no command delivers even alone (ShortAxes::alone), given up by active FTC: the laws
  /// stop integrating and adapting there, and still push with what is left; 0: none (always, for a passive law).
  std::uint8_t given_up_axes = 0;
};

/// How long τ must stay beyond the thrusters' authority before its short axes are declared (s): a
/// start-up or onset transient that saturates for a few steps is not a lack of authority.
inline constexpr double kShortDeclareS = 0.5;
/// How long it must fit again before the declaration is withdrawn (s).
inline constexpr double kShortClearS = 1.0;
/// The check arms this long after the controller's first step (s): the pull-in from the initial pose error (paper
/// scenarios: 0.5, 1 and 0.5 m, 0.2 rad) saturates the vertical ring for up to 1.2 s, and up to 5.6 s with 0.15 s of
/// thruster lag (fault1-lag, min-max): demand beyond reach, but no lasting loss.
inline constexpr double kShortArmS = 10.0;

/// The controller: state = integrals, RBF weights, β̂. step() never allocates nor throws. It runs the law of
/// params.mode: APISM-FTC and its variants, or a baseline (the PID's ∫η̃ is the integral kept here).
class ApismController {
 public:
  /// Builds the controller on the nominal model and the thruster matrix B.
  ApismController(const RigidBodyParams& nominal, const Mat68& b, const ApismParams& params);
  /// Back to the initial state (integrals zero, initial weights, β̂ = 0).
  void reset();
  /// One control step at time t (s) from the measured state, advancing the adaptation by dt (s).
  ControlOutput step(double dt, const VehicleState& measured, const ReferenceSample& ref);
  /// Uses Ê for the allocation (active FTC); std::nullopt returns to the passive B⁺.
  void set_effectiveness_estimate(const std::optional<Vec8>& e_hat);
  /// The parameters.
  const ApismParams& params() const { return params_; }
  /// The RBF weights now.
  const RbfWeights& weights() const { return weights_; }
  /// β̂ now.
  double beta_hat() const { return beta_hat_; }
  /// The allocator (strategy and its state).
  const Allocator& allocator() const { return allocator_; }
  /// The allocator, to choose a strategy before the run.
  Allocator& allocator() { return allocator_; }

 private:
  /// τ of the PID baseline into out (tau_model: feedforward and ḡ, tau_pi: the feedback).
  void pid_law(const VehicleState& x, const ReferenceSample& ref, ControlOutput& out) const;
  /// τ of the sliding-mode baseline into out (tau_model: τ1 on ν_r, tau_switch: −M̄K sat(s/φ)).
  void smc_law(const VehicleState& x, const ReferenceSample& ref, ControlOutput& out) const;
  /// Allocates out.tau, adds the null-space dither, clips, and flags a non-finite result (kNonFiniteOutput, zero thrust): false then.
  bool allocate(ControlOutput& out);
  /// 1 on every axis the allocation can still push along, 0 on those the rank guard gave up: the laws stop
  /// correcting errors there (through J⁻¹ a yaw error nothing can correct would leak into the roll and pitch
  /// rates), while out.eta_err and out.nu_err still report them.
  Vec6 law_mask() const;
  /// Advances the authority check by dt_ with this step's τ (short_declared_, given_up_). The levels are weighed
  /// (Allocator::short_axes, a few min-max) only when a declaration is due, the fit (one min-max) every step.
  void check_authority(const Vec6& tau);
  /// 0 on the axes given up for lack of authority (given_up_), 1 elsewhere: where integrals and adaptation stop.
  Vec6 kept_mask() const;

  RigidBodyParams nominal_;
  ApismParams params_;
  Mat6 m_;          // M̄
  Mat6 m_inv_;      // M̄⁻¹
  Mat6 m_k3_inv_;   // M̄ K3⁻¹
  Allocator allocator_;
  NullSpaceDither dither_;
  LagCompensator lag_compensator_;  // identity unless lag_compensation.enabled
  double dt_ = 0.0;  // period of the step being computed (s)
  double t_ = 0.0;  // time of the step being computed (s): the dither's phase
  Vec6 eta_err_int_ = Vec6::Zero();  // ∫η̃ dt
  Vec6 nu_err_int_ = Vec6::Zero();   // ∫ν̃ dt
  RbfWeights weights_;
  double beta_hat_ = 0.0;
  double beyond_for_s_ = 0.0;        // how long τ has been beyond the thrusters without a break (s)
  double fit_for_s_ = 0.0;           // how long it has fitted again (s)
  double named_for_s_ = 0.0;         // how long ago the declared axes were named (s)
  std::uint8_t short_declared_ = 0;  // the axes declared short
  std::uint8_t given_up_ = 0;        // of those, the axes given up (active FTC only)
  std::optional<double> first_t_;           // time of the first step since reset (s): the check's arming
};

/// The controller's analytic ν̇_c: −J⁻¹J̇J⁻¹a + J⁻¹ȧ with a = η̇d − K1η̃ − K2∫η̃ and
/// ȧ = η̈d − K1(Jν − η̇d) − K2η̃. Exposed so tests can compare it with a finite difference.
Vec6 virtual_velocity_rate(const Vec6& eta, const Vec6& nu, const ReferenceSample& ref, const Vec6& eta_err,
                           const Vec6& eta_err_int, const Vec6& k1, const Vec6& k2);

/// ν_c of (12).
Vec6 virtual_velocity(const Vec6& eta, const ReferenceSample& ref, const Vec6& eta_err, const Vec6& eta_err_int,
                      const Vec6& k1, const Vec6& k2);

/// η̃ = η − ηd with the three angles wrapped to (−π, π].
Vec6 pose_error(const Vec6& eta, const Vec6& eta_d);

}  // namespace auv
