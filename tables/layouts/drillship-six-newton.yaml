# A six-unit drillship in newtons and metres (illustrative, not a particular ship): L = 228 m,
# three bow and three stern azimuths of 5.5 MW (about 800 kN of bollard thrust each, in N), sectors
# that keep the wash off the hull and the moonpool's riser. Positions in m from midships
# (x forward, y starboard). The six-unit issue-19 acceptance layout (README "Real units"). It names
# no grid, so it gets the default of a fully limited layout: capacity shells (docs/formats.md).
name: drillship-six-newton
description: Six azimuths in N and metres, L = 228 m.
thrusters:
  - {name: aft-port,      x: -100.0, y: -12.0, mount_angle_deg: -150, max_swing_deg: 80, thrust_coefficient: 20000, max_thrust: 800000}
  - {name: aft-centre,    x: -108.0, y:   0.0, mount_angle_deg:  180, max_swing_deg: 60, thrust_coefficient: 20000, max_thrust: 800000}
  - {name: aft-starboard, x: -100.0, y:  12.0, mount_angle_deg:  150, max_swing_deg: 80, thrust_coefficient: 20000, max_thrust: 800000}
  - {name: bow-port,      x:   95.0, y: -10.0, mount_angle_deg:  -30, max_swing_deg: 80, thrust_coefficient: 20000, max_thrust: 800000}
  - {name: bow-centre,    x:  104.0, y:   0.0, mount_angle_deg:    0, max_swing_deg: 60, thrust_coefficient: 20000, max_thrust: 800000}
  - {name: bow-starboard, x:   95.0, y:  10.0, mount_angle_deg:   30, max_swing_deg: 80, thrust_coefficient: 20000, max_thrust: 800000}
