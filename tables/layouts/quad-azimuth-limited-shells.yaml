# Four azimuth thrusters, two aft and two forward, each swinging 75 deg about a diagonal mount:
# the test suite's second fixture with thrust limits and the yaw-first policy, as a shell table
# (directions x cube-norm shells up to the attainable set, whose bounding box sets the scale).
name: quad-azimuth-limited-shells
description: Four-thruster test layout with thrust limits (two aft, two bow azimuths on diagonal mounts).
thrusters:
  - {name: aft-port,       x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: aft-starboard,  x: -1.0, y:  0.5, mount_angle_deg:  135, max_swing_deg: 75, thrust_coefficient: 8, max_thrust: 0.6}
  - {name: bow-port,       x:  1.0, y: -0.4, mount_angle_deg:  -45, max_swing_deg: 75, thrust_coefficient: 5, max_thrust: 0.4}
  - {name: bow-starboard,  x:  1.0, y:  0.4, mount_angle_deg:   45, max_swing_deg: 75, thrust_coefficient: 5, max_thrust: 0.4}
saturation: {policy: yaw-first}
grid:
  kind: shells
  face_points: 13
  shells: 6
