# Test fixture of tests/capability/produced_force_test.cpp: the quad layout
# (tables/layouts/quad-azimuth.yaml) with 40 deg sectors and the bow pair on one switchboard.
# A forbidden zone in aft-port's sector gives it two pieces (a failure set of
# combination sets), on a 3^3 box.
# Without the bow pair the aft pair points astern only, so most nodes of that failure are
# infeasible: built with thrustlut_add_table(... ALLOW_INFEASIBLE), as a failure set because
# the layout names its redundancy groups.
name: quad-narrow-zone
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 40, thrust_coefficient: 8, forbidden_zones: [{from_deg: -140, to_deg: -130}]}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 40, thrust_coefficient: 8}
  - {name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 40, thrust_coefficient: 5}
  - {name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 40, thrust_coefficient: 5}
redundancy_groups:
  - {name: bow, thrusters: [bow-port, bow-starboard]}
grid:
  X: {min: -1.0, max: 1.0, points: 3}
  Y: {min: -1.0, max: 1.0, points: 3}
  N: {min: -1.0, max: 1.0, points: 3}
