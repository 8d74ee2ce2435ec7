# The paper layout with the swing-free configuration of `scripts/swing-study` (issue 12): the
# bow-weighted bias allocation of kajiwara2009-biased-bow.yaml (the bow, which swings most with its
# 90 deg sector, pushes forward with thrust 1; the aft units 30 deg off their mounts with 1/sqrt(3))
# and a swing weight of 4 on every unit, so that the demand's small changes are met by changing thrust
# along each unit's mount rather than by turning it (docs/allocation.md#swing-weight). Its default
# run-time level is 0.045, the one at which it meets issue 12's goal (docs/results.md#swing-study).
name: kajiwara2009-biased-swing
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
    swing_weight: 4
  - name: aft-port
    x: -0.8660254037844386
    y: -0.5
    mount_angle_deg: -120
    max_swing_deg: 60
    thrust_coefficient: 10
    swing_weight: 4
  - name: bow
    x: 1.0
    y: 0.0
    mount_angle_deg: 0
    max_swing_deg: 90        # pi / 2
    thrust_coefficient: 10
    swing_weight: 4
# B in mounting-frame components: aft units at theta = +-30 deg with thrust 1/sqrt(3), bow (1, 0);
# it produces no force (X: 2 (1/sqrt 3) cos 150 deg + 1 = 0; Y and N cancel by symmetry).
objective: {kind: biased, bias: 0.045, pattern: [0.5, 0.28867513459481287, 0.5, -0.28867513459481287, 1, 0]}
grid:
  kind: shells
  face_points: 25  # 25 x 25 directions per face, 2 x 16 + 1 levels of (|tau| : b); `check --accuracy`:
  shells: 16       # sub-optimality in sum |T - b B|^2 mean 1.6e-5, p99 3.1e-4 over the box; up to
                   # 0.54 at |tau| <= b / 10 (the aft units, at 0.58 b, reach their sector edges
                   # between the first levels, where the interpolation cannot follow the kink)
  X: {min: -1.0, max: 1.0}
  Y: {min: -1.0, max: 1.0}
  N: {min: -1.0, max: 1.0}
