# Test fixture of tests/capability/produced_force_test.cpp: the quad layout
# (tables/layouts/quad-azimuth.yaml) with 40 deg sectors and the bow pair on one switchboard.
# Without the bow pair the aft pair points astern only, so most nodes of that failure are
# infeasible: built with thrustlut_add_table(... ALLOW_INFEASIBLE), as a failure set because
# the layout names its redundancy groups.
name: quad-narrow
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 40, thrust_coefficient: 8}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 40, thrust_coefficient: 8}
  - {name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 40, thrust_coefficient: 5}
  - {name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 40, thrust_coefficient: 5}
redundancy_groups:
  - {name: bow, thrusters: [bow-port, bow-starboard]}
grid:
  X: {min: -1.0, max: 1.0, points: 5}
  Y: {min: -1.0, max: 1.0, points: 5}
  N: {min: -1.0, max: 1.0, points: 5}
