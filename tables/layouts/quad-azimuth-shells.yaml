# Four azimuth thrusters, two aft and two forward, each swinging 75 deg about a diagonal mount:
# the test suite's second fixture as a shell table (29 x 29 directions per face).
name: quad-azimuth-shells
description: Four-thruster test layout (two aft, two bow azimuths on diagonal mounts).
thrusters:
  - {name: aft-port,       x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8}
  - {name: aft-starboard,  x: -1.0, y:  0.5, mount_angle_deg:  135, max_swing_deg: 75, thrust_coefficient: 8}
  - {name: bow-port,       x:  1.0, y: -0.4, mount_angle_deg:  -45, max_swing_deg: 75, thrust_coefficient: 5}
  - {name: bow-starboard,  x:  1.0, y:  0.4, mount_angle_deg:   45, max_swing_deg: 75, thrust_coefficient: 5}
grid:
  kind: shells
  face_points: 29
  X: {min: -1.0, max: 1.0}
  Y: {min: -1.0, max: 1.0}
  N: {min: -1.0, max: 1.0}
