# The paper layout of Kajiwara et al. (docs/allocation.md#paper-layout) as a shell table: 77 x 77
# directions per face of the cube |tau_a| <= 1 (35,574 nodes, as many as the 33^3 box), uniform face
# coordinates (the O(1) cell search of a uniform axis), one shell,
# exact at every magnitude (docs/allocation.md#shell-tables).
name: kajiwara2009-shells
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
  kind: shells
  face_points: 77
  face_spacing: uniform
  X: {min: -1.0, max: 1.0}
  Y: {min: -1.0, max: 1.0}
  N: {min: -1.0, max: 1.0}
