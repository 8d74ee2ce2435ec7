# The paper layout with the power objective (sum |T~_i|^(3/2) / sqrt(k_i), docs/allocation.md#power-objective):
# the same 33^3 box as the paper table, for the power comparison of `scripts/swing-study`.
name: kajiwara2009-power
description: >-
  Kajiwara, Ueda, Nakamura, Kimura: three azimuth thrusters, two aft at +-120 deg swinging 60 deg,
  one forward swinging 90 deg; k = 10.
thrusters:
  - name: aft-starboard       # y is starboard-positive
    x: -0.8660254037844386   # -sqrt(3)/2
    y: 0.5
    mount_angle_deg: 120     # 2 pi / 3
    max_swing_deg: 60        # pi / 3
    thrust_coefficient: 10
  - name: aft-port
    x: -0.8660254037844386
    y: -0.5
    mount_angle_deg: -120
    max_swing_deg: 60
    thrust_coefficient: 10
  - name: bow
    x: 1.0
    y: 0.0
    mount_angle_deg: 0
    max_swing_deg: 90        # pi / 2
    thrust_coefficient: 10
grid:
  X: {min: -1.0, max: 1.0, points: 33}
  Y: {min: -1.0, max: 1.0, points: 33}
  N: {min: -1.0, max: 1.0, points: 33}
objective: power
