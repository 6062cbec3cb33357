#pragma once
/// [project, issue 12] Fault detection and isolation from the vehicle's motion alone: each thruster's
/// effectiveness ê_i ∈ [0, 1] from the sampled (noisy) state, the commanded thrust and the nominal model, never
/// from telemetry, the true parameters or the delivered thrust. Allocation-free; one update per control period.
///
/// Why it works where a passive filter drifts. M̄ν̇ + n̄(η, ν) = B diag(u) e + d: with e (8) and the lumped model
/// error d (6) unknown, one instant gives 6 equations for 14 unknowns, and the controller moves u with d, so
/// "T1 and T3 at 0.83" and "all four horizontal at 0.915" explain the same motion. Two things separate them:
/// - a dither u_d in the null space of B (B u_d = 0: a healthy vehicle feels nothing), which a fault turns into a
///   force B diag(u_d)(e − 1) at the dither's frequencies: that reveals every pattern but the uniform loss of each
///   thruster group (B diag(n) 1 = B n = 0);
/// - learning e only after a change is detected (a CUSUM on the Kalman filter's normalised innovation), with d
///   held while it learns: the jump of the force residual at the onset then tells the uniform part from the
///   slowly varying d.
#include <optional>

#include "auv/core/rigid_body.hpp"
#include "auv/core/types.hpp"

namespace auv {

/// Tuning of the null-space dither (issue 12: at most 10 N per thruster).
struct DitherParams {
  double amplitude_n = 0.0;   ///< peak dither per thruster (N); 0: off
  double frequency_hz = 1.3;  ///< frequency of the first null-space direction (Hz); the second runs at √2 × it
  /// Peak of a felt yaw moment (N·m), through B⁺, at √3 × frequency_hz; 0: off. It makes a uniform loss of every
  /// thruster observable (the null-space tones cannot see it); its thrust is taken from the amplitude's 10 N.
  double felt_yaw_moment_nm = 0.0;
};

/// The thrust that gives a yaw moment of M (N·m) and nothing else, B⁺'s yaw column × M (N per thruster): the felt
/// moment's share of the dither.
Vec8 felt_yaw_thrust(const Mat68& b, double moment_nm);

/// The most the felt yaw moment M asks of one thruster (N), max_i |felt_yaw_thrust(B, M)_i|.
double felt_peak_n(const Mat68& b, double moment_nm);

/// u_d(t) = A (n₁ sin 2πf t + n₂ sin 2π√2 f t) + B⁺ [0; m(t)], n₁, n₂ a basis of null(B) scaled so |u_d,i| ≤ A on
/// every thruster (with the felt moment's share taken first), m(t) = [0, 0, M sin 2π√3 f t] the felt yaw moment (off
/// unless M > 0).
class NullSpaceDither {
 public:
  /// The basis from B's singular vectors; B must have nullity 2 (ODIN: one pattern per thruster ring).
  NullSpaceDither(const Mat68& b, const DitherParams& params);
  /// The dither at time t (s), in N; zero when the amplitude is 0.
  Vec8 at(double t) const;
  /// The two null-space directions (columns), each scaled as used.
  const Eigen::Matrix<double, kThrusters, 2>& basis() const { return basis_; }

 private:
  DitherParams params_;
  Eigen::Matrix<double, kThrusters, 2> basis_;
  Vec8 felt_;  ///< B⁺'s yaw column, scaled by felt_yaw_moment_nm (N)
};

/// Tuning of the motion estimator.
struct MotionFdiParams {
  double sensor_noise = 1e-3;        ///< assumed σ of each measured velocity component (m/s, rad/s)
  double settle_s = 10.0;            ///< the detector arms this long after the first sample (start-up transient)
  double disturbance_rate = 0.3;     ///< random-walk rate of d's forces (N/√s): how fast the model error drifts
  double disturbance_moment_rate = 0.05;  ///< and of its moments (N·m/√s)
  /// Random-walk rate of e while learning (1/√s): over the 15 s window it adds σ 0.008 to each ê. With 0.003, 1–3
  /// of 12 fault1 seeds ended the window outside ±0.03 (docs/fdi.md, "The prior at the onset").
  double learn_rate = 0.002;
  double learn_window_s = 15.0;      ///< how long e learns after a detection (s)
  double hold_s = 0.3;               ///< d is held this long after a detection: the residual's jump is e's
  /// Added to each ê_i's variance at a detection, (0.045)²: how far the first innovations may push it. They still
  /// carry the onset's transient: with (0.1)² fault1's T1 and T3 (0.83) fell to 0 within 0.2 s, and all eight took
  /// 2.4–5.7 s to be within ±0.05. It needs the thrusters' dead band told (thrusters.dead_band_n): docs/fdi.md.
  double onset_variance = 0.002;
  double cusum_drift = 4.0;          ///< κ: CUSUM of (NIS − 6 − κ); NIS of a healthy step has mean 6
  double cusum_threshold = 150.0;    ///< h: alarm when the CUSUM exceeds it
  /// Random-walk rate of the thrusters' common factor c once armed (1/√s), outside the windows too; 0: off (c stays
  /// 1). Only with the felt yaw moment (DitherParams::felt_yaw_moment_nm): without it c is unobservable along the
  /// helix and drifts with the model error (a healthy run's sank to 0.938 in 300 s). Set freeze_damping with it.
  double common_rate = 0.0;
  /// θ is taken as calibrated once the detector arms (its covariance zeroed, its value kept). The common factor's
  /// companion: at the felt moment's tone yaw is damping-dominated, the response c / (1 + θ_r), so with both free c
  /// trades against θ along their ratio.
  bool freeze_damping = false;
  /// The thrusters' lag the prediction assumes (s); motion_fdi_params() sets it from thrusters.lag_s.
  double thrust_lag_s = 0.0;
  /// The thrusters' dead band the prediction assumes (N): commands of magnitude up to it deliver nothing (before the
  /// lag, as the emulator applies it); motion_fdi_params() sets it from thrusters.dead_band_n.
  double thrust_dead_band_n = 0.0;
  double damping_error_sigma = 0.3;  ///< prior σ of θ, the nominal rotational damping's relative error; 0: trust it
  /// Prior σ of w, the error of the nominal net weight W − B (N); 0: trust it. ODIN's true plant is about 125 N heavy
  /// where the nominal model thinks it neutral.
  double weight_error_sigma_n = 200.0;
  /// The consistency guard: the estimate is declared inconsistent while the detector fires on more than this share
  /// of the steps (averaged over kFireRateTimeConstantS); 1: never. A model that explains the motion fires for a
  /// second or two after an onset; one that cannot (an unknown lag, a dead band) fires on nearly every step.
  double inconsistent_fire_share = 0.5;
  /// The start-up guard: the estimate is declared inconsistent as the detector arms when, run unarmed over the
  /// settling's last quarter, it would have fired on more than this share of the steps; 1: never. Measured on
  /// fault1-lag: 0.05 with its 0.15 s lag told, 0.12 with 0.2 s told, 0.38-0.39 with 0.15 s not told; 0 with ideal
  /// thrusters.
  double settle_fire_share = 0.25;
};

/// Time constant of the detector's firing rate the consistency guard averages (s).
inline constexpr double kFireRateTimeConstantS = 5.0;

/// What the estimator says after an update.
struct FdiEstimate {
  Vec8 effectiveness = Vec8::Ones();  ///< ê, each in [0, 1]
  Vec8 sigma = Vec8::Zero();          ///< its standard deviation (the confidence)
  bool alarm = false;                 ///< a change is being learnt, or some ê_i is confidently below 0.95
  std::optional<double> last_detection_s;  ///< time the detector last fired; empty: never yet
  double cusum = 0.0;                 ///< the detector's statistic now
  double fire_rate = 0.0;             ///< share of recent steps on which the detector fired (over ~5 s)
  /// Share of the settling's last quarter on which the detector, not yet armed, would have fired.
  double settle_fire_share = 0.0;
  /// False, for the rest of the estimator's life, from the arming on when the unarmed detector fired too often while
  /// settling (settle_fire_share above MotionFdiParams::settle_fire_share), or once the armed one has kept firing
  /// (fire_rate above MotionFdiParams::inconsistent_fire_share): the model does not explain the motion and ê is not
  /// to be acted on.
  bool consistent = true;
  Vec6 damping_error = Vec6::Zero();  ///< θ: the nominal damping's relative error it has learnt, per axis
  Vec6 model_error = Vec6::Zero();    ///< d: the lumped model error now (N, N·m)
  double weight_error_n = 0.0;        ///< w: how much heavier in water than the nominal model the vehicle is (N)
  double common_factor = 1.0;         ///< c ∈ [0, 1]: the thrusters' common factor (effectiveness is c·ê)
};

/// Kalman filter on x = [ν; e; d; θ; w; c] (28):
/// ν̇ = M̄⁻¹(B diag(u) c e + d − C̄(ν)ν − (I + diag θ)D̄(ν)ν − ḡ(η) − w r(η))
/// over each period, measuring ν; a CUSUM on its innovation opens a learning window for e. θ, learnt all the time
/// from the vehicle's own motion, keeps a wrong nominal damping (the true plant's is 20 % higher) from biasing ê.
/// w is the net weight's error, a force along the world's vertical: r(η) = −R(η)ᵀ e_z, ḡ's force rows per newton of
/// net weight, turns it into the body frame as the vehicle rolls and pitches, which the body-frame walk of d cannot
/// follow (its 125 N, turned by a pitch that rings at start-up behind a 0.15 s thrust lag, made the detector fire on
/// fault1-lag before any fault).
class MotionFdi {
 public:
  /// x = [ν (6); e (8); d (6); θ (6); w (1); c (1)], θ_i the relative error of the nominal damping on axis i, c the
  /// thrusters' common factor (1 and certain unless MotionFdiParams::common_rate walks it).
  static constexpr int kStates = kDof + kThrusters + kDof + kDof + 1 + 1;
  using VecX = Eigen::Matrix<double, kStates, 1>;
  using MatX = Eigen::Matrix<double, kStates, kStates>;

  /// On the nominal model and B.
  MotionFdi(const RigidBodyParams& nominal, const Mat68& b, const MotionFdiParams& params);
  /// Folds in the state measured at t and the command u (N) that will be held until the next update, dt (s) later.
  /// Non-finite input is skipped (the filter restarts its prediction from the next good sample).
  void update(const VehicleState& measured, const Vec8& command_n, double dt);
  /// The estimate now.
  const FdiEstimate& estimate() const { return out_; }

 private:
  RigidBodyParams nominal_;
  Mat68 b_;
  Mat6 m_inv_;
  MotionFdiParams params_;
  VecX x_ = VecX::Zero();
  MatX p_ = MatX::Zero();
  bool predicted_ = false;     // x_ holds a prediction for the next measurement
  std::optional<double> t0_;   // first sample's time
  double learn_until_ = -1.0;  // e learns while t < this
  double hold_until_ = -1.0;   // d is held while t < this
  bool learning_ = false;      // the window was open at the last update
  double settle_cusum_ = 0.0;  // the unarmed detector's statistic, over the settling's last quarter
  int settle_steps_ = 0, settle_fires_ = 0;  // its steps and firings
  bool armed_ = false;         // the detector is armed (the settling is over)
  Vec8 thrust_ = Vec8::Zero(); // the thrust the prediction takes as delivered (N): the command through the lag
  FdiEstimate out_;
};

/// What the active allocation takes from the motion estimate: ê while it is consistent; otherwise nothing: the
/// allocation is the passive B⁺ from then on.
inline std::optional<Vec8> motion_allocation_estimate(const FdiEstimate& e) {
  return e.consistent ? std::optional<Vec8>(e.effectiveness) : std::nullopt;
}

/// Isolation tolerances of issue 12: all eight within ±0.05 of the truth, then within ±0.03.
inline constexpr double kIsolationTolerance = 0.05;
inline constexpr double kIsolationTightTolerance = 0.03;

/// The estimator's figures over a run (metrics.json's "fdi").
struct FdiMetrics {
  Vec8 final_estimate = Vec8::Ones();      ///< ê at the last sample
  std::optional<double> detection_time_s;  ///< first alarm at or after the onset, from the onset (s)
  std::optional<double> isolation_time_s;  ///< from the onset until every |ê_i − e_i| ≤ 0.05 for good (s)
  std::optional<double> isolation_tight_time_s;  ///< the same within ±0.03 (s)
  std::optional<double> false_alarm_s;     ///< time of an alarm before any fault (s); empty: none
  std::optional<double> inconsistent_s;    ///< first time the consistency guard refused the estimate (s); empty: never
  double settle_fire_share = 0.0;          ///< the start-up guard's share (FdiEstimate::settle_fire_share) at the end
  double max_error_after_isolation = 0.0;  ///< max |ê_i − e_i| from the isolation to the end (≤ 0.05 by definition)
  /// max |ê_i − e_i| from the onset to the end: how well a gradual loss (fault2's ramp) is tracked; empty: no fault
  std::optional<double> max_error_after_onset;
};

/// Scores an estimator's run against the truth, one sample at a time, in bounded memory.
class FdiScorer {
 public:
  /// onset_s: the first fault's onset; empty: a healthy run (only false alarms are scored).
  explicit FdiScorer(std::optional<double> onset_s) : onset_(onset_s) {}
  /// Adds the estimate at time t beside the true effectiveness then.
  void add(double t, const FdiEstimate& est, const Vec8& truth);
  /// The figures so far.
  FdiMetrics finish() const;

 private:
  std::optional<double> onset_;
  FdiMetrics m_;
  std::optional<double> good_since_;        // ±0.05 held since this time (at or after the onset)
  std::optional<double> tight_good_since_;  // ±0.03 held since
  double max_error_since_good_ = 0.0;
};

}  // namespace auv
