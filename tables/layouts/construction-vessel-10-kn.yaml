# A ten-unit DP construction vessel in kN and metres (illustrative, not a particular ship): L = 200 m,
# B = 40 m; four bow azimuths, two amidships, four stern azimuths, each with a sector that keeps
# its wash off the hull and its neighbours. Forces in kN, moments in kN m, positions in m from
# midships (x forward, y starboard). The issue-19 acceptance layout: generates, checks and keeps
# its capacity in saturation in the yard's units (README "Real units"). It names no grid, so it
# gets the default of a fully limited layout: capacity shells (docs/formats.md).
name: construction-vessel-10-kn
description: Ten azimuths in kN and metres, L = 200 m.
thrusters:
  - {name: bow-1p,  x:  92.0, y: -6.0, mount_angle_deg:  -60, max_swing_deg: 80, thrust_coefficient: 0.9, max_thrust: 750}
  - {name: bow-1s,  x:  92.0, y:  6.0, mount_angle_deg:   60, max_swing_deg: 80, thrust_coefficient: 0.9, max_thrust: 750}
  - {name: bow-2p,  x:  80.0, y: -9.0, mount_angle_deg:  -90, max_swing_deg: 70, thrust_coefficient: 0.9, max_thrust: 750}
  - {name: bow-2s,  x:  80.0, y:  9.0, mount_angle_deg:   90, max_swing_deg: 70, thrust_coefficient: 0.9, max_thrust: 750}
  - {name: mid-p,   x:   5.0, y: -16.0, mount_angle_deg: -90, max_swing_deg: 85, thrust_coefficient: 1.2, max_thrust: 1000}
  - {name: mid-s,   x:   5.0, y:  16.0, mount_angle_deg:  90, max_swing_deg: 85, thrust_coefficient: 1.2, max_thrust: 1000}
  - {name: stern-1p, x: -85.0, y: -14.0, mount_angle_deg: -135, max_swing_deg: 80, thrust_coefficient: 1.4, max_thrust: 1100}
  - {name: stern-1s, x: -85.0, y:  14.0, mount_angle_deg:  135, max_swing_deg: 80, thrust_coefficient: 1.4, max_thrust: 1100}
  - {name: stern-2p, x: -95.0, y:  -6.0, mount_angle_deg:  180, max_swing_deg: 60, thrust_coefficient: 1.4, max_thrust: 1100}
  - {name: stern-2s, x: -95.0, y:   6.0, mount_angle_deg:  180, max_swing_deg: 60, thrust_coefficient: 1.4, max_thrust: 1100}
