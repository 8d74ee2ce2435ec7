# The limited paper fixture (max_thrust 0.5) with the biased objective at a fixed level of 0.05: with
# thrust limits a biased table is a box table holding its layout's level
# (docs/allocation.md#biased-tables).
name: kajiwara2009-limited-biased
description: >-
  Kajiwara, Ueda, Nakamura, Kimura: three azimuth thrusters, two aft at +-120 deg swinging 60 deg,
  one forward swinging 90 deg; k = 10; max_thrust 0.5 each.
thrusters:
  - name: aft-starboard       # y is starboard-positive
    x: -0.8660254037844386   # -sqrt(3)/2
    y: 0.5
    mount_angle_deg: 120     # 2 pi / 3
    max_swing_deg: 60        # pi / 3
    thrust_coefficient: 10
    max_thrust: 0.5
  - name: aft-port
    x: -0.8660254037844386
    y: -0.5
    mount_angle_deg: -120
    max_swing_deg: 60
    thrust_coefficient: 10
    max_thrust: 0.5
  - name: bow
    x: 1.0
    y: 0.0
    mount_angle_deg: 0
    max_swing_deg: 90        # pi / 2
    thrust_coefficient: 10
    max_thrust: 0.5
objective: {kind: biased, bias: 0.05}
grid:
  X: {points: 17}
  Y: {points: 17}
  N: {points: 17}
