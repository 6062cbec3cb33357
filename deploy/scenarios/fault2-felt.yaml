# [project, issue 12] fault2's uniform loss (E = (1 − (t−20)/600) I from 20 s) found from the motion alone.
# The null-space dither cannot see a loss shared by every thruster (B·diag(u_d)·c·1 = c·B·u_d = 0), and along the
# steady helix the controller's own thrust cannot tell it from the model error. So a felt yaw moment of 1 N·m
# (√3 × 1.3 Hz, its thrust taken from the dither's 10 N) excites it, and the estimator's common factor walks at
# 0.001/√s once the detector arms, θ (the damping error) frozen from then on. docs/fdi.md, "A uniform loss".
#   build/bin/auv-sim run --scenario fault2-felt --sensor-noise 1e-3 --out runs/fault2-felt
scenario: fault2-felt
duration_s: 150
fdi:
  enabled: true
  dither: {felt_yaw_moment_nm: 1.0}
  estimator: {common_rate: 0.001, freeze_damping: true}
faults:
  - {thruster: all, kind: effectiveness, value: 0.0, start_s: 20, ramp_s: 600}
