# The anti-windup study (docs/vessels.md#anti-windup): the MSS OSV (sim/vessels/mss-osv.yaml) holds
# position in head weather, the weather swings abeam at 150 s and is then beyond what the thrusters
# can balance (the allocator saturates and the vessel is pushed off), and swings back ahead at 300 s.
# Run it with --anti-windup on and off: without anti-windup the integral winds up while saturated and
# the vessel overshoots once the weather is back within reach.
# Directions: wind, current and wave drift all `from_deg` (where they come from), earth frame.
# The weather is ours (not from MSS); the wave drift's mean is a round number that saturates abeam.
name: osv-weather-swing
description: MSS OSV, head weather swinging abeam (beyond its capability) at 150 s and back at 300 s.
duration_s: 700
control_dt_s: 0.1
plant_dt_s: 0.02
environment:
  wind: {speed: 20, from_deg: 0}
  current: {speed: 0.5, from_deg: 0}
  wave_drift: {mean: 600, from_deg: 0}
controller: {omega_n_rad_s: [0.1, 0.1, 0.3], zeta: [1, 1, 1], reference_time_constant_s: 30}   # SIMosv.m's design
events:
  - {t: 150, wind: {speed: 20, from_deg: 90}, current: {speed: 0.5, from_deg: 90}, wave_drift: {mean: 1000, from_deg: 90}}
  - {t: 300, wind: {speed: 20, from_deg: 0}, current: {speed: 0.5, from_deg: 0}, wave_drift: {mean: 600, from_deg: 0}}
