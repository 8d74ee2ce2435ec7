# A 10 m / 10 deg box manoeuvre of MSS's supply vessel (sim/vessels/mss-supply.yaml) in a moderate
# environment: 10 m/s wind and 0.5 m/s current, collinear, both coming from 045 deg (north-east).
# Directions: the wind's from_deg (where it comes from, as weather is reported), the current's
# from_deg too (MSS's beta_Vc would be the opposite, 225 deg: where the water goes).
# Controller: SIMsupply.m's design (MSS CRAFT/SHIP/SIMsupply.m:30-32: wn = diag(0.1, 0.1, 0.2),
# zeta = 1, T_f = 10 s); the box and the weather are ours.
name: supply-box
description: MSS supply vessel, 10 m / 10 deg box in 10 m/s wind and 0.5 m/s current from 045 deg.
duration_s: 850
control_dt_s: 0.1          # SIMsupply.m:21 h
plant_dt_s: 0.02
environment:
  wind: {speed: 10, from_deg: 45}
  current: {speed: 0.5, from_deg: 45}
controller:
  omega_n_rad_s: [0.1, 0.1, 0.2]
  zeta: [1, 1, 1]
  integral_ratio: 0.1
  reference_time_constant_s: 10
events:                    # the box: ahead 10 m, to starboard 10 m, heading +10 deg, back
  - {t: 100, setpoint: {x: 10}}
  - {t: 250, setpoint: {y: 10}}
  - {t: 400, setpoint: {psi_deg: 10}}
  - {t: 550, setpoint: {x: 0}}
  - {t: 700, setpoint: {y: 0, psi_deg: 0}}
