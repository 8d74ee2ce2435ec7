# Tables built with every build. The paper layout is compiled into the thrustlut executable (its
# built-in table for `simulate dp`); the others serve the tests and benchmarks.
thrustlut_add_table(kajiwara2009 LAYOUT layouts/kajiwara2009.yaml)
thrustlut_add_table(quad_azimuth LAYOUT layouts/quad-azimuth.yaml)
thrustlut_add_table(hexa_drillship LAYOUT layouts/hexa-drillship.yaml)
# The same layouts with thrust limits (format v2 saturation): the tests' and benchmarks' limited
# fixtures. Their grid boxes are the attainable sets' bounding boxes.
thrustlut_add_table(kajiwara2009_limited LAYOUT layouts/kajiwara2009-limited.yaml)
thrustlut_add_table(quad_azimuth_limited LAYOUT layouts/quad-azimuth-limited.yaml)
thrustlut_add_table(hexa_drillship_limited LAYOUT layouts/hexa-drillship-limited.yaml)
# Shell tables (grid kind shells, docs/allocation.md#shell-tables): the paper layout with as many
# nodes as its 33^3 box, the quad fixture, and the quad fixture with limits and yaw-first.
thrustlut_add_table(kajiwara2009_shells LAYOUT layouts/kajiwara2009-shells.yaml)
thrustlut_add_table(quad_azimuth_shells LAYOUT layouts/quad-azimuth-shells.yaml)
thrustlut_add_table(quad_azimuth_limited_shells LAYOUT layouts/quad-azimuth-limited-shells.yaml)
# Capacity shells (docs/allocation.md#capacity-shells): the limited paper layout naming no grid, so
# with the default grid of fully limited layouts.
thrustlut_add_table(kajiwara2009_limited_capacity LAYOUT layouts/kajiwara2009-limited-capacity.yaml)
# Biased objective (docs/allocation.md#biased-tables): the paper layout as a bias-shell table (bias
# level set at run time) and the limited paper fixture at a fixed level.
thrustlut_add_table(kajiwara2009_biased LAYOUT layouts/kajiwara2009-biased.yaml)
thrustlut_add_table(kajiwara2009_limited_biased LAYOUT layouts/kajiwara2009-limited-biased.yaml)
# Thruster types (issue 20, convex stage): Fossen's MSS offshore supply vessel as published (bow
# tunnels, +-60 deg stern azimuths) and with 360-degree stern azimuths; kN and metres. The latter
# names redundancy groups: its consumers (gen, sim and capability tests) want the intact table alone.
thrustlut_add_table(mss_osv LAYOUT layouts/mss-osv.yaml)
thrustlut_add_table(mss_osv_360 LAYOUT layouts/mss-osv-360.yaml NO_FAILURE_TABLES)
# Non-convex allowed sets (issue 20): the MSS OSV refitted with 360-degree stern azimuths and
# forbidden zones facing each other, a combination set of 4 tables (docs/allocation.md#combinations).
thrustlut_add_table(mss_osv_refit LAYOUT layouts/mss-osv-refit.yaml SET)
# Failure tables (issue 22): the MSS OSV with 360-degree stern azimuths and its redundancy groups,
# the intact table and one per group failure in one file, with its C++ header (kFailureSet).
thrustlut_add_table(mss_osv_360_failures LAYOUT layouts/mss-osv-360.yaml FAILURE_TABLES)
# Failure tables of the refit OSV (forbidden zones): a combination set per configuration (format 5).
thrustlut_add_table(mss_osv_refit_failures LAYOUT layouts/mss-osv-refit.yaml FAILURE_TABLES)
