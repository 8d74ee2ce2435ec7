# The swing study's hold (docs/vessels.md#swing-study): the MSS OSV (sim/vessels/mss-osv.yaml) holds
# position and heading for 10 minutes in moderate weather with a sensor signal on its measurements:
# the setting where a swing-free table earns its keep (the paper's calm 60-s hold does not tell).
# Directions: all from_deg (where the weather comes from), earth frame. The weather is ours; the
# random parts (NORSOK gusts, the drift's slow variation) follow `seed` (--seed overrides).
name: osv-hold
description: MSS OSV holding 10 minutes in 12 m/s gusty wind, 0.5 m/s current and slow wave drift from 030 deg, with a sensor signal.
duration_s: 600
control_dt_s: 0.1
plant_dt_s: 0.02
seed: 1
environment:
  wind: {speed: 12, from_deg: 30, gusts: norsok}
  current: {speed: 0.5, from_deg: 30}
  wave_drift: {mean: 150, from_deg: 30, spread: 50, time_constant_s: 100}
controller: {omega_n_rad_s: [0.1, 0.1, 0.3], zeta: [1, 1, 1], reference_time_constant_s: 30}   # SIMosv.m's design
sensor_noise: {amplitude: {x: 0.1, y: 0.1, psi_deg: 0.1}, frequency_hz: 0.2}
