# The limited paper fixture with no grid named: the default grid of a fully limited layout,
# capacity-fraction shells (docs/allocation.md#capacity-shells).
# The paper layout of Kajiwara et al. (docs/allocation.md#paper-layout) with a thrust limit of 0.5 on
# every unit: the limited fixture of the tests and benchmarks. The grid box is left to the generator:
# the attainable set's bounding box.
name: kajiwara2009-limited-capacity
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
