# Six azimuth thrusters as on a drillship (three aft, three forward), sectors limited to keep the
# wash off the hull and the riser, each limited to 0.8: the limited six-thruster fixture.
name: hexa-drillship-limited
description: Six-thruster layout, three aft and three bow azimuths with limited sectors.
thrusters:
  - {name: aft-port,       x: -1.0, y: -0.6, mount_angle_deg: -150, max_swing_deg: 80, thrust_coefficient: 10, max_thrust: 0.8}
  - {name: aft-centre,     x: -1.1, y:  0.0, mount_angle_deg:  180, max_swing_deg: 60, thrust_coefficient: 10, max_thrust: 0.8}
  - {name: aft-starboard,  x: -1.0, y:  0.6, mount_angle_deg:  150, max_swing_deg: 80, thrust_coefficient: 10, max_thrust: 0.8}
  - {name: bow-port,       x:  1.0, y: -0.6, mount_angle_deg:  -30, max_swing_deg: 80, thrust_coefficient: 10, max_thrust: 0.8}
  - {name: bow-centre,     x:  1.1, y:  0.0, mount_angle_deg:    0, max_swing_deg: 60, thrust_coefficient: 10, max_thrust: 0.8}
  - {name: bow-starboard,  x:  1.0, y:  0.6, mount_angle_deg:   30, max_swing_deg: 80, thrust_coefficient: 10, max_thrust: 0.8}
grid:
  X: {points: 11}
  Y: {points: 11}
  N: {points: 11}
