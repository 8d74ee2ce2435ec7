# The wind of issue 32's sign-convention case, for examples/capability/forward-azimuths.yaml
# (docs/capability.md#example-forward-only-stern-azimuths): loads on the hull (docs/capability.md#sign-convention)
# at 20 m/s, kN: from the bow the wind pushes the hull astern (X = -100), from starboard it pushes
# it to port (Y = -30). No current, no waves, no dynamic allowance, so the numbers check by hand.
description: head/beam wind table at 20 m/s for the forward-only azimuth example, allowance 1
dynamic_allowance: 1
wind:
  reference_speed: 20
  loads: [[0, -100, 0, 0], [90, 0, -30, 0], [180, 100, 0, 0], [270, 0, 30, 0], [360, -100, 0, 0]]
