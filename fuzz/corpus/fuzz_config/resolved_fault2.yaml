# Resolved configuration (every value); loadable with --scenario this-file.yaml
scenario: fault2
duration_s: 150
rates:
  controller_hz: 100
  plant_hz: 1000
vehicle:
  mass_kg: 125
  radius_m: 0.31
  cg_below_centre_m: 0.050000000000000003
  water_density: 1000
  vehicle_density: 965
  gravity_mps2: 9.8100000000000005
  dt1: 148
  dt2: 100
  d1: 280
  d2: 230
thrusters:
  umax_n: 150
  vertical_radius_m: 0.38100000000000001
  horizontal_radius_m: 0.50800000000000001
plant:
  mass_scale: 1.1000000000000001
  inertia_scale: 1.1000000000000001
  damping_scale: 1.2
  disturbance:
    amplitude: [5, 5, 3, 1, 1, 1]
    omega_radps: [0.10000000000000001, 0.10000000000000001, 0.050000000000000003, 0.10000000000000001, 0.10000000000000001, 0.10000000000000001]
    phase_rad: [0, 1.5707963267948966, 0, 0, 1.5707963267948966, 0]
  initial:
    eta: [0.5, -1, 0.5, 0.10000000000000001, 0.20000000000000001, 0.20000000000000001]
    nu: [0, 0, 0, 0, 0, 0]
controller:
  mode: apism
  allocation: pseudo_inverse
  k1: [1, 1, 1, 3, 3, 3]
  k2: [0.01, 0.01, 0.01, 0.5, 0.5, 0.5]
  k3: [0.5, 0.5, 0.5, 0.25, 0.25, 0.25]
  alpha: [1, 1, 0.5, 0.5, 0.001]
  ks: [1, 1, 1, 1, 1, 1]
  boundary_layer: 0
  leakage: 0
  min_width: 0.050000000000000003
  seed: 1
  initial_weight_max: 0.10000000000000001
  active_allocation: false
  estimator_time_constant_s: 0.20000000000000001
reference:
  kind: helix
  helix:
    radius_m: 1
    omega_radps: 0.15707963267948966
    z0_m: 1
    climb_mps: 0.050000000000000003
    pitch_rad: -0.30816907111598496
    yaw0_rad: 0
  setpoint: [0, 0, 0, 0, 0, 0]
faults:
  - {thruster: all, kind: effectiveness, value: 0, start_s: 20, ramp_s: 600, duration_s: 0, period_s: 1, announced: true}
metrics:
  epsilon: 0.01
  yaw_rate_band: 0.20000000000000001
  settle_hold_s: 10
stack:
  vehicle_id: 1
  state_rate_hz: 100
  command_timeout_s: 0.25
  state_max_age_s: 0.10000000000000001
  missing_state_periods: 10
  liveliness_lease_s: 0.20000000000000001
  deadline_periods: 5
  lockstep_timeout_s: 2
  alarm_position_error_m: 0.10000000000000001
  alarm_saturation_fraction: 0.5
  health_rate_hz: 10
