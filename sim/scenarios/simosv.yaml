# MSS's own DP example, SIMosv.m (github.com/cybergalactic/MSS, CRAFT/SHIP/SIMosv.m, revision of
# 2024-07-10), for the vessel sim/vessels/mss-osv.yaml. "SIMosv.m:N" is its line N.
# Conventions: the current's direction is where the water goes (towards_deg: MSS's beta_Vc, earth
# frame, from north towards east); headings from north towards east; the vessel starts at rest.
# Where this differs from SIMosv.m (docs/vessels.md#simosv):
#   - the set-point filter starts where the vessel is (SIMosv's starts at the origin, so its vessel
#     sees the 5 m offset at once); the integral uses the wrapped heading error;
#   - no sensor noise (SIMosv.m:139-141 adds 0.0001 randn m and rad; our sensor_noise is a sine);
#   - the plant has thruster dynamics (the vessel file's), which osv.m has not.
name: simosv
description: MSS SIMosv.m - hold the OSV in a 0.5 m/s current, heading 0 -> 40 deg at 50 s.
duration_s: 250            # SIMosv.m:69 T_final
control_dt_s: 0.05         # SIMosv.m:70 h (controller and allocation every step)
plant_dt_s: 0.01           # ours: 5 RK4 steps per control step (SIMosv.m: one RK4 step of h)
initial: {x: 5, y: 5, psi_deg: 0}        # SIMosv.m:108
setpoint: {x: 0, y: 0, psi_deg: 0}       # SIMosv.m:73-76
environment:
  current: {speed: 0.5, towards_deg: -140}   # SIMosv.m:79-80 Vc, betaVc (flowing towards 220 deg)
controller:                # SIMosv.m:103-105 and PIDnonlinearMIMO.m
  omega_n_rad_s: [0.1, 0.1, 0.3]             # wn = 0.1 diag(1, 1, 3)
  zeta: [1, 1, 1]
  integral_ratio: 0.1                         # Ki = Kp wn / 10
  reference_time_constant_s: 30               # T_f, first-order set-point filter
events:
  - {t: 50, setpoint: {psi_deg: 40}}         # SIMosv.m:144-145
