# An asymmetric layout for the capability analysis' sign convention (docs/capability.md#sign-convention,
# docs/capability.md#example-forward-only-stern-azimuths): two stern azimuths that can only push
# ahead, within +-30 deg of the bow, and one bow tunnel. Its attainable set is far from symmetric:
# it holds weather from the bow (the azimuths push ahead against the load) and none from astern
# (nothing pushes astern). Kilonewtons and metres; made up for the example, not a real vessel.
name: forward-azimuths
description: two forward-only stern azimuths (+-30 deg about the bow) and a bow tunnel; kN and metres.
thrusters:
  - {name: bow-tunnel, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, thrust_coefficient: 0.01, max_thrust: 150}
  - {name: stern-stbd, type: azimuth, x: -40, y: 6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 300}
  - {name: stern-port, type: azimuth, x: -40, y: -6, mount_angle_deg: 0, max_swing_deg: 30, thrust_coefficient: 0.02, max_thrust: 300}
