# Test fixture of tests/capability/produced_force_test.cpp: the quad layout
# (tables/layouts/quad-azimuth.yaml) with 40 deg sectors and the bow pair on one switchboard.
# Forces and moments scaled by 1e5 (positions kept), on a 3^3 box.
# Without the bow pair the aft pair points astern only, so most nodes of that failure are
# infeasible: built with thrustlut_add_table(... ALLOW_INFEASIBLE), as a failure set because
# the layout names its redundancy groups.
name: quad-narrow-large
thrusters:
  - {name: aft-port, x: -1.0, y: -0.5, mount_angle_deg: -135, max_swing_deg: 40, thrust_coefficient: 800000.0}
  - {name: aft-starboard, x: -1.0, y: 0.5, mount_angle_deg: 135, max_swing_deg: 40, thrust_coefficient: 800000.0}
  - {name: bow-port, x: 1.0, y: -0.4, mount_angle_deg: -45, max_swing_deg: 40, thrust_coefficient: 500000.0}
  - {name: bow-starboard, x: 1.0, y: 0.4, mount_angle_deg: 45, max_swing_deg: 40, thrust_coefficient: 500000.0}
redundancy_groups:
  - {name: bow, thrusters: [bow-port, bow-starboard]}
grid:
  X: {min: -100000.0, max: 100000.0, points: 3}
  Y: {min: -100000.0, max: 100000.0, points: 3}
  N: {min: -100000.0, max: 100000.0, points: 3}
