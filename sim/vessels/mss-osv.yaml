# The offshore supply vessel (OSV) of Fossen's MSS toolbox (github.com/cybergalactic/MSS), reduced
# to 3 DOF (surge, sway, yaw) in kN, metres, seconds: masses in t (= kN s^2/m), inertias in t m^2,
# damping in kN s/m (force per velocity), kN s (force per yaw rate, moment per velocity) and kN m s.
# Source: CRAFT/SHIP/models/osv.m, the newest stored copy (commit 108ceda; before the MSS
# re-organisation VESSELS/models/osv.m and VESSELS/osv.m). "osv.m:N" is its line N. The library
# functions it calls are in MSS LIBRARY/modeling (rbody.m, Dmtrx.m, XuuITTC.m, crossFlowDrag.m).
#   Main data (osv.m:61-65, 78-80): L = 83 m, B = 18 m, T = 5 m, rho = 1025 kg/m^3, Cb = 0.65;
#   nabla = Cb L B T = 4855.5 m^3; m = rho nabla = 4976887.5 kg = 4976.8875 t;
#   CG at r_bg = [-4.5, 0, -1.2] m from the CO (x forward, z down); R66 = 0.25 L = 20.75 m (osv.m:106).
#   Rigid body (osv.m:107 with rbody.m:42-44, 49-50): MRB = H(r_bg)' diag(m, m, m, I_g) H(r_bg),
#   H = [I, S(r_bg)'; 0, I] (Hmtrx.m). In rows/columns [1 2 6] that is
#     MRB11 = MRB22 = m,  MRB26 = MRB62 = m x_g = -22395.99375 t m,
#     MRB66 = m (R66^2 + x_g^2 + y_g^2) = 4976.8875 x 450.8125 = 2243643.09609375 t m^2.
#   Added mass (osv.m:115-121, 1e9 x the printed matrix, kg): MA11 = 1.0e6, MA22 = 3.4e6,
#     MA26 = MA62 = +10.7e6 kg m, MA66 = 1.7444e9 kg m^2 (MSS: from the look-alike supply vessel's
#     potential-theory data, osv.m:109-114).
#   M = MRB + MA (osv.m:124), rows/columns [1 2 6], kg -> t.
#   Older osv.m copies print other MA: mid-2024 (1e9 x [0.0006, 0.0020, -0.0091, 1.2416]) gives
#   M = [5576.89, 6976.89, -31495.99, 3485243.10]; the first one (1e10 x [0.0001, 0.0003, -0.0006,
#   0.1156]) gives [5976.89, 7976.89, -28395.99, 3399643.10] (M11, M22, M26, M66): notes file.
name: mss-osv
description: Fossen's MSS offshore supply vessel (osv.m), 3-DOF surge/sway/yaw reduction in kN, m, s.
force_unit: kN            # one of N, kN, MN; lengths m, times s, angles deg
# The thrusters (osv.m:69-73; each number's source in the layout file): two bow tunnels and two
# stern azimuths turning freely. SIMosv.m lets its azimuths swing +-60 deg and reverse (|u| <= 1),
# i.e. two opposite 120-deg sectors each; tables/layouts/mss-osv.yaml has them pushing ahead only,
# which cannot push astern at all (SIMosv's start at (5, 5) needs astern thrust at once), and the
# reversible pair of sectors is not yet a committed combination set (docs/vessels.md#simosv). The
# 360-degree units are the nearest layout that holds SIMosv's every demand: a superset of its sectors.
layout: ../../tables/layouts/mss-osv-360.yaml
mass_matrix:              # M = MRB + MA (osv.m:124), [1 2 6]; t, t m, t m^2
  - [5976.8875, 0, 0]                          # M11 = m + MA11 = 4976.8875 + 1000
  - [0, 8376.8875, -11695.99375]               # M22 = m + MA22 = 4976.8875 + 3400; M26 = m x_g + MA26 = -22395.99375 + 10700
  - [0, -11695.99375, 3988043.09609375]        # M66 = 2243643.09609375 + 1744400
damping_matrix:           # D = Dmtrx([T1 T2 T6], ...) (osv.m:128-134): Dmtrx.m:62-63 makes it
                          # diag(M11/T1, M22/T2, ..., M66/T6) from the 6x6 M's diagonal, T1 = T2 = 100 s,
                          # T6 = 1 s (osv.m:128-130); kN s/m, kN m s
  - [59.768875, 0, 0]                          # M11 / 100 s
  - [0, 83.768875, 0]                          # M22 / 100 s
  - [0, 0, 3988043.09609375]                   # M66 / 1 s (the yaw time constant is 1 s: stiff)
# Surge in osv.m:181-185: X = -exp(-3 |u_r|) D11 u_r + Xuu |u_r| u_r (k_u = 3), the linear part fading
# with speed, which this format cannot hold: D11 above is the full M11/T1 and dX below is added to it.
# (As written, osv.m:188 then zeroes its persistent D(1,1), so after the first call MSS's surge
# damping is the quadratic term alone; notes file.)
quadratic_damping: [2.302, 141.737, 2519949.35]   # force = -d |v_r| v_r per axis; kN s^2/m^2, kN s^2/m^2, kN m s^2
# dX = -Xuu of XuuITTC.m:32-39 (osv.m:184): 0.5 rho S (1 + k) Cf, k = 0.1, Mumford wetted area
#   S = 1.025 L (Cb B + 1.7 T) = 1718.5 m^2, ITTC-1957 Cf = 0.075 / (log10(Re) - 2)^2 at Re = L u_r / 1e-6;
#   Cf depends on speed: evaluated at u_r = 0.5 m/s (Re 4.15e7, Cf 0.002376) -> 2302 kg/m. It is 3.00 at
#   0.1 m/s, 2.07 at 1 m/s (kN s^2/m^2).
# dY, dN: osv.m:191 adds crossFlowDrag.m (lines 58-70): 20 strips at their midpoints x_i, rho = 1025,
#   Cd_2D = Hoerner(B, T) = 0.66641 (Hoerner.m's table interpolated at B/(2T) = 1.8), force
#   -0.5 rho T Cd_2D |v + x r| (v + x r) dx summed. Per axis (pure sway, pure yaw, the v-r coupling
#   dropped): dY = 0.5 rho T Cd_2D L = 141737 kg/m; dN = 0.5 rho T Cd_2D sum |x_i|^3 dx = 2.51995e9 kg m^2
#   (the integral's L^4/32 gives 2.5326e9).
dimensions: {length: 83, beam: 18, draught: 5, frontal_wind_area: 234, lateral_wind_area: 539.5}   # m, m^2
# length, beam, draught: osv.m:61-63. osv.m has no wind model and no wind areas: our estimate, for a
# PSV-type hull with the accommodation forward: frontal area = B x 13 m (freeboard ~2.5 m plus a
# ~10.5 m superstructure across the beam) = 234 m^2; lateral area = L x 6.5 m (freeboard 2.5 m along the
# length plus a 0.3 L long, 13 m high superstructure) = 539.5 m^2. For scale, MSS's own Blendermann
# example (ExWindForce.m, a 55 m research vessel) has A_F = 160.7 m^2, A_L = 434.8 m^2 (A_L/L = 7.9 m).
wind_model: {model: blendermann, vessel_type: offshore supply vessel}
# Row 11 of blendermann94.m's BDATA (LIBRARY/environment/blendermann94.m:27, 65): CD_t 0.90,
# CD_l_AF(bow) 0.55, CD_l_AF(stern) 0.80, delta 0.55, kappa 1.2 (Blendermann 1994).
thruster_dynamics: {slew_rate_deg_s: 17.19, thrust_time_constant_s: 1.0, thrust_rate_per_s: 0.1}
# slew_rate: SIMosv.m (CRAFT/SHIP, line 365) max_rate_alpha = 0.3 rad/s = 17.19 deg/s, a rate limit of
#   its SQP allocation (not an actuator model: osv.m applies the commanded angles at once).
# thrust_rate_per_s: SIMosv.m:366 max_rate_u = 0.1 per s on u = thrust / K_max (a fraction of the
#   rating per second), again an allocation constraint (0.3 in the older VESSELS/SIMosv.m).
# thrust_time_constant: neither osv.m nor SIMosv.m has actuator lag; 1 s is borrowed from MSS's
#   SIMsupply.m (CRAFT/SHIP, line 43: T_n = 1 s, first order on shaft speed, line 102): our assumption.
