#!/usr/bin/python3
"""Writes a report (README.md) from the outputs of scripts/demo.

usage: /usr/bin/python3 scripts/make_report.py [--runs build/runs/demo] [--out build/report] [--exe build/bin/thrustlut]

Every number in the report is read from the run's own files (the version table from `EXE --version`);
the figures are copied beside it. The figures an earlier README.md in --out linked are removed first;
no other file in --out is touched. (scripts/demo --refresh-report writes the committed report/.)
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def text(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def pkg_version(name):
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", name], capture_output=True, text=True)
        return out.stdout.strip() or "?"
    except OSError:
        return "?"


def first_line(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "?"


def f(v, digits=4):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return "%.2e" % v
    return ("%." + str(digits) + "f") % v


def yes(ok):
    return "**holds**" if ok else "**does not hold**"


class Report:
    def __init__(self, runs, out, exe):
        self.runs, self.out, self.exe = runs, out, exe
        self.lines = []
        self.figures = []

    def w(self, s=""):
        self.lines.append(s)

    def figure(self, src, name, caption):
        if not os.path.exists(src):
            return
        shutil.copy(src, os.path.join(self.out, name))
        self.figures.append(name)
        self.w("![%s](%s)" % (caption, name))
        self.w()

    def table(self, header, rows):
        self.w("| " + " | ".join(header) + " |")
        self.w("|" + "---|" * len(header))
        for r in rows:
            self.w("| " + " | ".join(str(x) for x in r) + " |")
        self.w()


def dp_totals(m):
    return {
        "travel": sum(m["azimuth_travel_rad"]),
        "reversals": sum(m["swing_reversals"]),
        "nmax": max(m["max_shaft_speed"]),
        "nint": sum(m["shaft_speed_integral"]),
    }


def bench_times(path):
    """Mean ns per call for lut/pinv (throughput) and median ns for the online solvers."""
    if not os.path.exists(path):
        return {}
    data = load(path)
    out = {}
    for b in data.get("benchmarks", []):
        name = b["name"].split("/")[0]
        if name in ("BM_lut_paper", "BM_pinv_paper"):
            out[name] = b["cpu_time"] if b.get("time_unit") == "ns" else b["cpu_time"]
        elif "median_ns" in b:
            out[name] = b["median_ns"]
        if name == "BM_dp_case2_lut" and "realtime_factor" in b:
            out["realtime"] = b["realtime_factor"]
    return out


def bench_filter():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench", "demo-filter")
    return text(path).strip() if os.path.exists(path) else "?"


def vessel_section(r, runs):
    """'Your vessel in the loop': the MSS OSV in MSS's SIMosv.m with lut, pinv and qp (scripts/demo's
    runs/vessel/: simosv-{lut,pinv,qp}/metrics.json, simosv_metrics.md and the two figures). Every
    number is read at report time from those files, the scenario, the vessel and the layouts."""
    import yaml  # Debian's python3-yaml, beside matplotlib
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    folder = os.path.join(runs, "vessel")
    with open(os.path.join(root, "sim", "scenarios", "simosv.yaml"), encoding="utf-8") as fh:
        sc = yaml.safe_load(fh)
    with open(os.path.join(root, "sim", "vessels", "mss-osv.yaml"), encoding="utf-8") as fh:
        vessel = yaml.safe_load(fh)
    with open(os.path.join(root, "tables", "layouts", "mss-osv.yaml"), encoding="utf-8") as fh:
        published = yaml.safe_load(fh)
    m = {a: load(os.path.join(folder, "simosv-%s" % a, "metrics.json")) for a in ("lut", "pinv", "qp")}
    cur = sc["environment"]["current"]
    step = [e for e in sc.get("events", []) if "psi_deg" in e.get("setpoint", {})]
    swings = sorted({t["max_swing_deg"] for t in published["thrusters"] if "max_swing_deg" in t})
    slew = vessel["thruster_dynamics"]["slew_rate_deg_s"]
    dt = sc["control_dt_s"]
    g = lambda v: "%g" % v  # noqa: E731  (numbers as the files print them)
    r.w("## Your vessel in the loop: MSS's SIMosv")
    r.w()
    r.w("Fossen's MSS offshore supply vessel (`sim/vessels/mss-osv.yaml`, from osv.m) in MSS's own DP example "
        "SIMosv.m (`sim/scenarios/simosv.yaml`, `thrustlut simulate dp --vessel ... --scenario ...`): a %s m/s "
        "current flowing towards %s deg, the vessel starting at (%s m, %s m) to hold the origin, %s, %s s "
        "simulated with a control step of %s s." % (
            g(cur["speed"]), g(cur["towards_deg"]), g(sc["initial"]["x"]), g(sc["initial"]["y"]),
            "; ".join("the heading set-point %s deg from %s s" % (g(e["setpoint"]["psi_deg"]), g(e["t"]))
                      for e in step) or "heading held", g(sc["duration_s"]), g(dt)))
    r.w("It uses `tables/layouts/mss-osv-360.yaml`, the stern azimuths turning freely, because the published "
        "units (`tables/layouts/mss-osv.yaml`: +-%s deg, pushing forward only) cannot push astern." %
        "/".join(g(x) for x in swings))
    r.w("pinv is MSS's own allocation: the azimuths held at the fixed angles that minimise the configuration "
        "matrix's condition number, an unweighted pseudoinverse and each unit clipped to its limits; qp solves "
        "the exact QP online at every step with the thrust limits and each azimuth's reach in one step (slew "
        "rate %s deg/s x %s s = %.2f deg); lut is the table (`thrustlut generate "
        "tables/layouts/mss-osv-360.yaml --no-failure-tables`)." % (g(slew), g(dt), slew * dt))
    r.w("RMS position error lut %s m, pinv %s m, qp %s m (largest %s, %s, %s m); allocation time per step "
        "%s, %s and %s µs on average." % tuple(
            [f(m[a]["position_error_rms_m"], 3) for a in ("lut", "pinv", "qp")] +
            [f(m[a]["position_error_max_m"], 3) for a in ("lut", "pinv", "qp")] +
            ["%.3g" % (1e6 * m[a]["allocation_time_per_step_s"]["mean"]) for a in ("lut", "pinv", "qp")]))
    r.w()
    for line in text(os.path.join(folder, "simosv_metrics.md")).splitlines():
        if line.strip():
            r.w(line)
    r.w()
    r.figure(os.path.join(folder, "simosv_response.png"), "simosv_response.png",
             "SIMosv: x, y and heading against time with the references (dashed), and the track from above")
    r.figure(os.path.join(folder, "simosv_thrusters.png"), "simosv_thrusters.png",
             "SIMosv: each thruster's absolute angle and thrust with its limits (red), per allocator")


def capability_section(r, runs):
    """'DP capability': the MSS OSV's capability plot, intact and after each redundancy group's
    failure (scripts/demo's runs/capability/: capability.json and capability.png), read at report time."""
    folder = os.path.join(runs, "capability")
    c = load(os.path.join(folder, "capability.json"))
    s = c["summary"]
    x = c.get("cross_check", {})
    g = lambda v: "%g" % v  # noqa: E731
    r.w("## DP capability: the MSS OSV")
    r.w()
    r.w("`thrustlut capability tables/layouts/mss-osv-360.yaml --environment "
        "capability/environments/osv-dnv-level1.yaml` (docs/capability.md): %d headings, the weather "
        "collinear and coming from each, loads times a dynamic allowance of %s, the limiting wind speed by "
        "bisection on the exact attainability LP to %s m/s, intact and with each redundancy group failed "
        "(%s). Wind from the vessel file's Blendermann model and areas, a current of 0.5 m/s through its "
        "damping, an assumed wave drift on a Pierson-Moskowitz sea: an engineering estimate, not a class "
        "DP capability number." % (
            len(c["headings_deg"]), g(c["dynamic_allowance"]), g(c["resolution_m_s"]),
            ", ".join("%s: %s" % (k, " + ".join(v)) for k, v in c["group_members"].items())))
    r.w()
    r.table(["", "bow (+-30 deg)", "all round"], [
        ["intact", "%.1f m/s" % s["intact_bow_min_m_s"], "%.1f m/s" % s["intact_min_m_s"]],
        ["worst single failure", "%.1f m/s" % s["wcsf_bow_min_m_s"], "%.1f m/s" % s["wcsf_min_m_s"]],
    ])
    worst = {}
    for name in c["wcsf_group"]:
        worst[name] = worst.get(name, 0) + 1
    r.w("The worst failure per heading: %s. %d LP solves." % (
        ", ".join("%s at %d headings" % (k, v) for k, v in worst.items()), c["search"]["lp_solves"]))
    if x:
        r.w("Cross-check on the generated box table `%s`: its allocator turns `saturated` before the exact "
            "edge at %d of the headings (mean %.2f m/s, largest %.2f m/s at %s deg) and after it at %d: a box "
            "table's saturation flag is safe and pessimistic near the limit." % (
                x["table"], x["headings_saturated_early"], x["mean_abs_difference_m_s"],
                abs(x["largest_difference_m_s"]), g(x["at_heading_deg"]), x["headings_saturated_late"]))
    r.w()
    r.figure(os.path.join(folder, "capability.png"), "capability_osv.png",
             "MSS OSV DP capability: limiting wind speed per heading, intact (solid), worst single failure "
             "(dashed) and each group failed; bow sector +-30 deg shaded")
    fail = os.path.join(runs, "failure")
    if os.path.exists(os.path.join(fail, "lut", "metrics.json")):
        names = [a for a in ("lut", "lut-noswitch", "pinv", "qp") if os.path.exists(os.path.join(fail, a, "metrics.json"))]
        runs_m = {a: load(os.path.join(fail, a, "metrics.json"))["failure"] for a in names}
        f0 = runs_m["lut"]
        rec = lambda v: "not by the end" if v is None else "%.0f s" % v  # noqa: E731
        r.w("### A single failure in the loop")
        r.w()
        r.w("`thrustlut simulate dp --vessel sim/vessels/mss-osv.yaml --scenario sim/scenarios/osv-failure.yaml "
            "--allocator lut|pinv|qp [--no-switch]`: the group %s trips at %g s, the allocator is told at %g s "
            "(docs/capability.md#failure-in-the-loop)." % (f0["group"], f0["t_s"], f0["detected_s"]))
        r.w()
        r.table(["allocator", "what it did", "position excursion", "heading excursion", "back within tolerance"], [
            [label, runs_m[a]["allocator_response"] or "nothing (keeps commanding the dead unit)",
             "%.2f m" % runs_m[a]["position_excursion_m"], "%.4f rad" % runs_m[a]["heading_excursion_rad"],
             rec(runs_m[a]["recovery_time_s"])]
            for a, label in (("lut", "lut (failure tables)"), ("lut-noswitch", "lut, --no-switch"), ("pinv", "pinv"),
                             ("qp", "qp (online, without the failed unit)")) if a in runs_m])
        r.figure(os.path.join(fail, "osv_response.png"), "failure_osv_response.png",
                 "MSS OSV: position and heading when the port stern azimuth fails, per allocator")
        bow = os.path.join(fail, "lut-bow", "metrics.json")
        if os.path.exists(bow):
            b = load(bow)
            counts = b.get("allocation_status", {})
            r.w()
            r.w("**The force the allocator reports after a failure.** With the bow tunnels failed at %g s "
                "(`--fail bow@%g`), the switching tables' `produced` is what the returned commands give, "
                "also where the two stern azimuths left cannot give the demand (%s calls `saturated`, %s "
                "`infeasible`); the controller's anti-windup integrates the difference "
                "(docs/allocation.md#thruster-command). Position excursion %.2f m, heading %.4f rad." % (
                    b["failure"]["t_s"], b["failure"]["t_s"], counts.get("saturated", 0),
                    counts.get("infeasible", 0), b["failure"]["position_excursion_m"],
                    b["failure"]["heading_excursion_rad"]))
            r.w()
            r.figure(os.path.join(fail, "osv-produced_forces.png"), "failure_osv_forces.png",
                     "MSS OSV with switching failure tables: the force demanded (thin) and produced (thick) "
                     "when the bow tunnels fail and when the port stern azimuth fails")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="build/runs/demo")
    ap.add_argument("--out", default="build/report")
    ap.add_argument("--exe", default="build/bin/thrustlut")
    a = ap.parse_args()
    runs = a.runs
    os.makedirs(a.out, exist_ok=True)
    old_readme = os.path.join(a.out, "README.md")
    if os.path.exists(old_readme):  # the figures the earlier report linked (none is a path outside --out)
        for name in set(re.findall(r"\]\(([^)/]+\.png)\)", text(old_readme))):
            if os.path.exists(os.path.join(a.out, name)):
                os.remove(os.path.join(a.out, name))
    r = Report(runs, a.out, a.exe)

    gen = text(os.path.join(runs, "generate.txt"))
    acc = load(os.path.join(runs, "accuracy.json"))
    check = text(os.path.join(runs, "check.txt"))
    dp = load(os.path.join(runs, "dp", "summary.json"))["cases"]
    ap0 = load(os.path.join(runs, "autopilot", "metrics.json"))
    ap2 = load(os.path.join(runs, "autopilot-disturbed", "metrics.json"))
    bench = bench_times(os.path.join(runs, "bench.json"))
    sha = re.search(r"layout sha256\s+(\w+)", gen).group(1)
    wall = re.search(r"wall time\s+(.*)", gen).group(1)
    nodes = re.search(r"nodes\s+(.*)", gen).group(1)

    r.w("# thrustlut demo report")
    r.w()
    r.w("Written by `scripts/demo` (`scripts/make_report.py`) from the outputs in `%s/`. Every number "
        "below was measured by that run; rerunning regenerates this page (only timings change)." % runs)
    r.w()
    r.w("## What was run")
    r.w()
    r.w("```sh")
    for cmd in [
        "thrustlut generate tables/layouts/kajiwara2009.yaml -o %s/kajiwara2009.h5 --cpp %s/kajiwara2009.hpp" % (runs, runs),
        "thrustlut check %s/kajiwara2009.h5" % runs,
        "thrustlut check %s/kajiwara2009.h5 --accuracy --json" % runs,
        "thrustlut simulate dp --all --table %s/kajiwara2009.h5 --out %s/dp" % (runs, runs),
        "thrustlut simulate autopilot --out %s/autopilot" % runs,
        "thrustlut simulate autopilot --disturbance-deg 2 --bias-correction on --out %s/autopilot-disturbed" % runs,
        "thrustlut-bench --benchmark_filter='%s'" % bench_filter(),
        "/usr/bin/python3 sim/plot_dp.py %s/dp" % runs,
        "/usr/bin/python3 sim/plot_autopilot.py %s/autopilot" % runs,
        "/usr/bin/python3 sim/plot_autopilot.py %s/autopilot-disturbed" % runs,
        "thrustlut generate tables/layouts/kajiwara2009-limited.yaml [--saturation yaw-first] -o %s/limited[-yaw].h5" % runs,
        "thrustlut attainable %s/limited.h5 -o %s/attainable.csv" % (runs, runs),
        "thrustlut simulate dp --case 5 --table %s/limited[-yaw].h5 [--allocator qp|pinv] --out %s/case5/..." % (runs, runs),
        "/usr/bin/python3 sim/plot_saturation.py attainable|case5 ...",
        "thrustlut generate tables/layouts/mss-osv-360.yaml --no-failure-tables -o %s/osv-360.h5 --quiet" % runs,
        "thrustlut simulate dp --vessel sim/vessels/mss-osv.yaml --scenario sim/scenarios/simosv.yaml "
        "--allocator lut|pinv|qp --table %s/osv-360.h5 --out %s/vessel/simosv-..." % (runs, runs),
        "/usr/bin/python3 sim/plot_vessel.py --run lut=... --run pinv=... --run qp=... "
        "--layout tables/layouts/mss-osv-360.yaml --out %s/vessel/simosv" % runs,
        "thrustlut capability tables/layouts/mss-osv-360.yaml --environment capability/environments/osv-dnv-level1.yaml "
        "--table %s/osv-360.h5 --out %s/capability" % (runs, runs),
        "thrustlut generate tables/layouts/mss-osv-360.yaml --failure-tables -o %s/osv-failures.h5 --quiet" % runs,
        "thrustlut simulate dp --vessel sim/vessels/mss-osv.yaml --scenario sim/scenarios/osv-failure.yaml "
        "--allocator lut|pinv|qp [--no-switch] --table ... --out %s/failure/..." % runs,
    ]:
        r.w(cmd)
    r.w("```")
    r.w()
    r.table(["component", "version"], [
        ["thrustlut", first_line([a.exe, "--version"])],
        ["compiler", first_line(["c++", "--version"])],
        ["Eigen (libeigen3-dev)", pkg_version("libeigen3-dev")],
        ["Ipopt (coinor-libipopt-dev)", pkg_version("coinor-libipopt-dev")],
        ["Clp (coinor-libclp-dev)", pkg_version("coinor-libclp-dev")],
        ["NLopt (libnlopt-cxx-dev)", pkg_version("libnlopt-cxx-dev")],
        ["HDF5 (libhdf5-dev)", pkg_version("libhdf5-dev")],
        ["paper layout sha256", "`%s`" % sha],
    ])

    # ------------------------------------------------------------------ table
    r.w("## The paper table (kajiwara2009, 33 x 33 x 33 on [-1, 1]^3)")
    r.w()
    r.w("Generation: %s; wall time %s. `thrustlut check`: %s." % (
        nodes, wall, "all checks pass" if "table OK" in check else "**FAILED**"))
    r.w()
    r.w("Accuracy of the runtime against the exact online QP, %d random tau in the box (seed %d):" % (
        acc["samples"], acc["seed"]))
    r.w()
    s = acc["suboptimality"]
    r.table(["quantity", "value"], [
        ["relative sub-optimality (\\|T_lut\\|^2 - \\|T_opt\\|^2) / \\|T_opt\\|^2: mean", f(s["mean"])],
        ["... p99", f(s["p99"])],
        ["... max", f(s["max"])],
        ["max relative force error \\|A T - tau\\| / \\|tau\\|", f(acc["max_relative_force_error"])],
        ["max \\|theta\\| - theta_bar (negative or 0: inside)", f(acc["max_sector_violation_rad"])],
        ["max half-plane violation (G T)_i / max(1, \\|tau\\|)", f(acc["max_halfplane_violation"])],
    ])
    if bench:
        lut = bench.get("BM_lut_paper")
        rows = []
        for key, label in [("BM_lut_paper", "lut (table, runtime)"), ("BM_pinv_paper", "pinv (same conversion)"),
                           ("BM_activeset_paper_latency", "activeset (exact, warm-started, median)"),
                           ("BM_nlopt_paper_latency", "nlopt SLSQP (median)"),
                           ("BM_ipopt_paper_latency", "ipopt (reused application, median)")]:
            if key in bench:
                rows.append([label, f(bench[key], 1), f(bench[key] / lut, 2) if lut else "-"])
        r.w("Allocation time per call on this machine (one run of `thrustlut-bench`, ns; lut and pinv: "
            "Google Benchmark's mean per call; the online solvers: median of individually timed calls, "
            "which includes ~30 ns of clock overhead):")
        r.w()
        r.table(["method", "ns per call", "x lut"], rows)

    # ------------------------------------------------------------------ DP
    r.w("## DP closed loop: the paper's cases 1-4")
    r.w()
    r.w("Kajiwara et al. §3 (paper 001); model, parameters and decisions in [docs/dp.md](../docs/dp.md) "
        "and [docs/user-guide.md](../docs/user-guide.md#decisions-where-the-papers-are-silent) "
        "(omega = 10 rad/s; the literal 0.1 rad/s diverges).")
    r.w()
    rows = []
    for m in dp:
        t = dp_totals(m)
        rows.append([m["case"], m["allocator"], "on" if m["noise"] else "off",
                     f(m["rms_error"]["x"]), f(m["rms_error"]["y"]), f(m["rms_error"]["psi"]),
                     f(t["travel"], 1), t["reversals"],
                     f(m["max_angle_excess_rad"]["commanded"]), f(m["max_angle_excess_rad"]["actual"]),
                     f(t["nmax"], 3), f(t["nint"], 2), "yes" if m["diverged"] else "no"])
    r.table(["case", "allocator", "sensor signal", "RMS x [m]", "RMS y [m]", "RMS psi [rad]",
             "azimuth travel [rad]", "swing reversals", "max excess, commanded [rad]",
             "max excess, actual [rad]", "max shaft speed", "integral of n", "diverged"], rows)
    for m in dp:
        c = m["case"]
        r.figure(os.path.join(runs, "dp", "case%d" % c, "response.png"), "dp_case%d_response.png" % c,
                 "case %d: references vs response, commanded vs produced force" % c)
        r.figure(os.path.join(runs, "dp", "case%d" % c, "thrusters.png"), "dp_case%d_thrusters.png" % c,
                 "case %d: shaft speeds and swing angles with sector limits" % c)
    r.figure(os.path.join(runs, "dp", "comparison.png"), "dp_comparison.png", "cases compared")

    # ------------------------------------------------------------------ shell tables
    accs = load(os.path.join(runs, "accuracy-shells.json"))
    dps = load(os.path.join(runs, "dp-shells", "summary.json"))["cases"]
    r.w("## Shell tables: accurate at every magnitude")
    r.w()
    r.w("The paper layout as a shell table (`tables/layouts/kajiwara2009-shells.yaml`: 77 x 77 directions on "
        "each face of the cube, 35,574 nodes against the box's 35,937; "
        "[docs/allocation.md](../docs/allocation.md#shell-tables)). Sub-optimality against the exact QP per "
        "magnitude of tau (fraction of the box), %d samples each:" % accs["samples"])
    r.w()
    rows = []
    box_rows = {round(x["magnitude"], 6): x for x in acc.get("by_magnitude", [])}
    for x in accs["by_magnitude"]:
        b = box_rows.get(round(x["magnitude"], 6))
        rows.append([f(x["magnitude"], 3), f(b["suboptimality"]["mean"]) if b else "-", f(b["suboptimality"]["max"]) if b else "-",
                     f(x["suboptimality"]["mean"]), f(x["suboptimality"]["max"]), f(x["max_relative_force_error"])])
    r.table(["magnitude", "box 33^3: mean", "box: max", "shells: mean", "shells: max", "shells: max force error"], rows)
    rows = []
    bydp = {m["case"]: m for m in dp}
    for m in dps:
        if m["case"] < 2:
            continue
        b = bydp[m["case"]]
        rows.append([m["case"], f(m["rms_error"]["x"]), f(b["rms_error"]["x"]), f(m["rms_error"]["psi"]),
                     f(b["rms_error"]["psi"]), f(dp_totals(m)["travel"], 1), f(dp_totals(b)["travel"], 1),
                     f(dp_totals(m)["nint"], 2), f(dp_totals(b)["nint"], 2)])
    r.w("The DP cases with either table (sizes: shells %d bytes, box %d bytes):" % (
        os.path.getsize(os.path.join(runs, "shells.h5")), os.path.getsize(os.path.join(runs, "kajiwara2009.h5"))))
    r.w()
    r.table(["DP case", "RMS x shells", "RMS x box", "RMS psi shells", "RMS psi box", "travel shells [rad]",
             "travel box [rad]", "integral of n shells", "integral of n box"], rows)
    sweep = os.path.join(runs, "accuracy-sweep", "sweep.csv")
    if os.path.exists(sweep):
        import csv
        worst = {}
        with open(sweep, encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                key = (row["fixture"], row["kind"], int(row["nodes"]), int(row["bytes"]))
                worst[key] = max(worst.get(key, 0.0), float(row["max"]))
        rows = [[k[0], k[1], k[2], k[3], f(v)] for k, v in sorted(worst.items())]
        r.w("Accuracy against memory (`scripts/accuracy-sweep`): the worst sub-optimality over the magnitudes "
            "0.1 %, 1 %, 10 %, 100 % and 300 % of the box:")
        r.w()
        r.table(["fixture", "kind", "nodes", "file bytes", "worst sub-optimality"], rows)
        r.figure(os.path.join(runs, "accuracy-sweep", "sweep.png"), "accuracy_sweep.png",
                 "worst sub-optimality against table size, box vs shells")

    # ------------------------------------------------------------------ thrust limits
    lim = load(os.path.join(runs, "accuracy-limited.json"))
    limy = load(os.path.join(runs, "accuracy-limited-yaw.json"))
    genl = text(os.path.join(runs, "generate-limited.txt"))
    checkl = text(os.path.join(runs, "check-limited.txt"))
    r.w("## Thrust limits and saturation (format v2, beyond the papers)")
    r.w()
    r.w("The paper layout with max_thrust 0.5 on every unit (`tables/layouts/kajiwara2009-limited.yaml`, "
        "17^3 nodes, the box left to the generator: the attainable set's bounding box; model in "
        "[docs/allocation.md](../docs/allocation.md#thrust-limits)). Generation: %s; `thrustlut check`: %s." % (
            re.search(r"^\s*nodes\s+(.*)", genl, re.M).group(1) + ", wall time " +
            re.search(r"wall time\s+(.*)", genl).group(1), "all checks pass" if "table OK" in checkl else "**FAILED**"))
    r.w()
    rows = []
    for label, acc_l in [("direction", lim), ("yaw-first", limy)]:
        sat = acc_l["saturation"]
        rows.append([label, f(sat["saturated_fraction"], 3), f(sat["max_thrust_excess"]),
                     f(acc_l["max_relative_force_error"]),
                     f(acc_l["suboptimality"]["mean"]), f(acc_l["suboptimality"]["max"]),
                     f(sat["force_error"]["mean"]), f(sat["force_error"]["max"]),
                     f(sat["angle_rad"]["max"]) if label == "direction" else "-"])
    r.table(["policy", "saturated fraction", "max (T - T_max)/T_max", "max force error (ok samples)",
             "sub-optimality mean", "... max", "saturated: force vs exact policy, mean", "... max",
             "saturated: max angle to demand [rad]"], rows)
    r.figure(os.path.join(runs, "attainable.png"), "attainable.png",
             "the attainable set (N = const slices and the X-N slice at Y = 0) with the table's grid box")
    c5 = {}
    for name in ("lut-direction", "lut-yaw-first", "qp-direction", "qp-yaw-first", "pinv-clipped"):
        c5[name] = load(os.path.join(runs, "case5", name, "metrics.json"))
    r.w("Case 5: the paper's references x4 with max_thrust 0.5 (`thrustlut simulate dp --case 5`); the "
        "plant caps each thruster's thrust at max_thrust; pinv clips each thruster to its limit:")
    r.w()
    rows = []
    for name, m in c5.items():
        rows.append([name, f(m["rms_error"]["x"]), f(m["rms_error"]["y"]), f(m["rms_error"]["psi"]),
                     f(m.get("time_saturated_s"), 2), f(m.get("psi_error_rms_while_saturated")),
                     f(m.get("psi_error_max_while_saturated")), f(m.get("max_thrust_excess"))])
    r.table(["allocator", "RMS x [m]", "RMS y [m]", "RMS psi [rad]", "time saturated [s]",
             "RMS psi error while saturated", "max psi error while saturated", "max thrust excess"], rows)
    r.figure(os.path.join(runs, "case5.png"), "case5.png", "case 5: heading error; shaded where a thruster runs at max_thrust")

    # ------------------------------------------------------------------ forbidden zones
    osv = load(os.path.join(runs, "check-osv-refit.json"))
    zs = load(os.path.join(runs, "zone-switching", "metrics.json"))
    r.w("## Forbidden zones: the MSS supply vessel refitted (issue 20, beyond the papers)")
    r.w()
    r.w("Fossen's MSS offshore supply vessel with its stern azimuths turning freely, each kept out of a "
        "35-degree zone where its wash hits the other unit (`tables/layouts/mss-osv-refit.yaml`): a "
        "combination set of %d convex tables (docs/allocation.md#combinations). Sub-optimality against the "
        "exact optimum enumerated over every combination (`thrustlut check osv-refit.h5 --accuracy`), "
        "per magnitude of tau (fraction of the attainable box):" % len(osv["tables"]))
    r.w()
    r.table(["magnitude", "samples", "mean", "p99", "max", "with hysteresis: max", "hysteresis bound held"],
            [[f(q["magnitude"], 2), q["samples"], f(q["suboptimality_mean"]), f(q["suboptimality_p99"]),
              f(q["suboptimality_max"]), f(q["hysteresis_max"]), yes(q["bound_excess"] <= 1e-12)]
             for q in osv["by_magnitude"]])
    r.w("Every stored and sampled command stays out of the zones: %s. Under a DP controller's noisy demand "
        "(a turning load plus the case-3 sensor signal's force, %g min at 10 Hz, `scripts/zone-switching`) the "
        "stateless best switches %s times a minute, the hysteresis (h = %g) %s, with azimuth travel %s against "
        "%s rad/min." % (yes(osv["pass"]), zs["minutes"], f(zs["stateless"]["switches_per_minute"], 3),
                          zs["hysteresis_margin"], f(zs["hysteresis"]["switches_per_minute"], 3),
                          f(zs["hysteresis"]["azimuth_travel_rad_per_minute"], 3),
                          f(zs["stateless"]["azimuth_travel_rad_per_minute"], 3)))
    r.w()
    r.figure(os.path.join(runs, "osv-allowed-sets.png"), "osv_allowed_sets.png",
             "the OSV's allowed thrust directions seen from above: as published (tunnels, +-60 deg stern "
             "azimuths pushing forward) and refitted (360-degree stern azimuths with forbidden zones)")
    vessel_section(r, runs)
    capability_section(r, runs)

    # ------------------------------------------------------------------ autopilot
    sw = load(os.path.join(runs, "swing", "swing-study.json"))
    r.w("## Swing-free allocation: the paper's open question (issue 12, beyond the papers)")
    r.w()
    r.w("Paper 001 ends on case 3: a little sensor noise makes the optimal table swing the azimuths "
        "endlessly, and case 4's filter and dead zone stop it at a price in tracking. Biased tables "
        "(units pushing against each other, the level a run-time setting; docs/allocation.md#biased-tables) "
        "and the power objective, all with the case-3 signal over 60 s (`scripts/swing-study`):")
    r.w()
    r.table(["configuration", "travel [rad]", "x case 3", "RMS x, y, psi x case 2", "shaft-speed int. x case 2",
             "power int. x case 2"],
            [[q["config"], f(q["travel_rad"], 1), f(q["travel_vs_case3"], 2),
              "%s, %s, %s" % (f(q["rms_x_vs_case2"], 3), f(q["rms_y_vs_case2"], 3), f(q["rms_psi_vs_case2"], 3)),
              f(q["shaft_vs_case2"], 2), f(q["power_vs_case2"], 2)] for q in sw["runs"]])
    r.figure(os.path.join(runs, "swing", "swing-study.png"), "swing_study.png",
             "azimuth travel against shaft-speed integral, case-3 signal (dashed: issue 12's goal)")
    goal = sw["goal"]
    r.w("Issue 12's goal (travel <= %s x case 3, every RMS <= %s x case 2, shaft-speed integral <= %s x "
        "case 2): %s." % (goal["travel_vs_case3_max"], goal["rms_vs_case2_max"], goal["shaft_vs_case2_max"],
                          ("met by " + "; ".join(sw["goal_met_by"])) if sw["goal_met_by"] else
                          "**missed** by every configuration above (docs/results.md#swing-study)"))
    r.w()

    r.w("## Relay-tuned autopilot (Nakatani et al., paper 000), training ship Wakashio-maru")
    r.w()
    r.w("Model, relay method and estimates: [docs/autopilot.md](../docs/autopilot.md).")
    r.w()
    ship = ap0["ship"]
    r.w("Nomoto T = %s s, K = %s 1/s, steering gear T_r = %s s." % (ship["T"], ship["K"], ship["Tr"]))
    r.w()
    rows = []
    for label, m in [("no disturbance", ap0), ("2 deg disturbance, bias correction", ap2)]:
        rows.append([label, "analytic (eq. 4, 5)", f(m["analytic"]["Kc"]), f(m["analytic"]["Tc"], 3), "-", "-"])
        rows.append([label, "relay + describing function", f(m["relay"]["Kc"]), f(m["relay"]["Tc"], 3),
                     f(m["error_pct"]["relay_Kc"], 2), f(m["error_pct"]["relay_Tc"], 2)])
        rows.append([label, "model-based (exact relay oscillation)", f(m["model_based"]["Kc"]),
                     f(m["model_based"]["Tc"], 3), f(m["error_pct"]["model_Kc"], 2), f(m["error_pct"]["model_Tc"], 2)])
    r.table(["run", "estimate", "K_c", "T_c [s]", "K_c error [%]", "T_c error [%]"], rows)
    rows = []
    for label, m in [("no disturbance", ap0), ("2 deg disturbance, bias correction", ap2)]:
        rel = m["relay"]
        rows.append([label, rel["status"], f(rel["amplitude_deg"]), f(rel["period_s"], 3), f(rel["bias_deg"]),
                     rel["cycles"], f(m["exact_cycle"]["amplitude_deg"]), f(m["exact_cycle"]["period_s"], 3)])
    r.table(["run", "relay status", "amplitude [deg]", "period [s]", "bias M0 [deg]", "cycles",
             "exact cycle amplitude [deg]", "exact cycle period [s]"], rows)
    rows = []
    for src in ("analytic", "relay", "model_based"):
        g = ap0["gains"].get(src, {})
        cc = ap0["course_change"].get(src, {})
        rows.append([src, f(g.get("Kp")), f(g.get("Ti"), 3), f(g.get("Td"), 3), f(cc.get("overshoot_deg"), 3),
                     f(cc.get("settling_time_s"), 2), f(cc.get("max_rudder_deg"), 2), f(cc.get("iae"), 2)])
    r.table(["gains from", "K_p", "T_i [s]", "T_d [s]", "10 deg change: overshoot [deg]", "2 % settling [s]",
             "max rudder [deg]", "IAE [deg s]"], rows)
    for folder, prefix in [("autopilot", "autopilot"), ("autopilot-disturbed", "autopilot_disturbed")]:
        for png in sorted(glob.glob(os.path.join(runs, folder, "*.png"))):
            name = "%s_%s" % (prefix, os.path.basename(png))
            r.figure(png, name, "%s: %s" % (folder, os.path.basename(png)[:-4].replace("_", " ")))

    # ------------------------------------------------------------------ claims
    r.w("## The papers' claims, checked")
    r.w()
    r.w("001: Kajiwara et al., thrust allocation and the DP loop; 000: Nakatani et al., the relay-tuned "
        "autopilot (sources: [docs/design.md](../docs/design.md#sources)).")
    r.w()
    by = {m["case"]: m for m in dp}
    t = {c: dp_totals(by[c]) for c in by}
    rows = []
    c1, c2, c3, c4 = by[1], by[2], by[3], by[4]
    track = all(by[c]["rms_error"][k] <= lim for c in (1, 2) for k, lim in (("x", 0.08), ("y", 0.08), ("psi", 0.05)))
    rows.append(["001 case 1: the pseudoinverse tracks the references well",
                 "RMS x, y, psi = %s, %s, %s" % (f(c1["rms_error"]["x"]), f(c1["rms_error"]["y"]), f(c1["rms_error"]["psi"])),
                 yes(track)])
    rows.append(["001 case 1: its thrusters are forced into large rotations, angles unconstrained",
                 "commanded angles leave the sectors by up to %s rad; travel %s rad" % (
                     f(c1["max_angle_excess_rad"]["commanded"], 2), f(t[1]["travel"], 1)),
                 yes(c1["max_angle_excess_rad"]["commanded"] > 1.0)])
    rows.append(["001 case 2: the table holds the angle limits",
                 "max commanded excess %s rad (actual %s rad, servo overshoot)" % (
                     f(c2["max_angle_excess_rad"]["commanded"]), f(c2["max_angle_excess_rad"]["actual"], 3)),
                 yes(c2["max_angle_excess_rad"]["commanded"] <= 1e-9)])
    ratio_int = t[2]["nint"] / t[1]["nint"]
    ratio_max = t[2]["nmax"] / t[1]["nmax"]
    rows.append(["001 case 2: ... without much more shaft speed",
                 "integral of n: x%s of case 1; max n: x%s" % (f(ratio_int, 2), f(ratio_max, 2)),
                 yes(ratio_int <= 1.25) + ("" if ratio_max <= 1.25 else
                                           " for the shaft-speed integral; the peak is higher: inside the "
                                           "sectors part of the thrust cancels between thrusters")])
    rows.append(["001 case 3: a small sensor signal makes the table demand weak but frequent swinging",
                 "travel x%s and reversals x%s of case 2; max shaft speed %s vs %s" % (
                     f(t[3]["travel"] / t[2]["travel"], 2), f(t[3]["reversals"] / max(1, t[2]["reversals"]), 2),
                     f(t[3]["nmax"], 3), f(t[2]["nmax"], 3)),
                 yes(t[3]["travel"] >= 2 * t[2]["travel"])])
    worse = max(c4["rms_error"][k] / c2["rms_error"][k] for k in ("x", "y", "psi"))
    rows.append(["001 case 4: filtering the control force with a dead zone eases the swinging",
                 "travel x%s of case 3" % f(t[4]["travel"] / t[3]["travel"], 2),
                 yes(t[4]["travel"] <= 0.7 * t[3]["travel"])])
    rows.append(["001 case 4: ... at the cost of DP performance",
                 "worst RMS error x%s of case 2" % f(worse, 2), yes(worse > 1.0)])
    rows.append(["001 §2.2: the interpolated optimal c keeps the force exact and the sectors held",
                 "force error %s, sector excess %s rad, sub-optimality mean %s (p99 %s)" % (
                     f(acc["max_relative_force_error"]), f(acc["max_sector_violation_rad"]), f(s["mean"]), f(s["p99"])),
                 yes(acc["max_relative_force_error"] <= 1e-12 and acc["max_sector_violation_rad"] <= 1e-12)])
    rows.append(["001 §3.1: the printed parameters (omega = 0.1 rad/s) reproduce the phenomena",
                 "read literally the loop diverges (`thrustlut simulate dp --azimuth-omega 0.1`); omega = 10 rad/s used",
                 "**does not hold** as printed (docs/dp.md#decisions: 0.1 read as the 0.1 s time scale)"])
    swr = {q["config"]: q for q in sw["runs"]}
    cured = [q for q in sw["runs"] if q["group"] in ("biased", "fading", "bow-weighted", "swing-weighted") and q["travel_vs_case3"] <= 0.4
             and max(q["rms_x_vs_case2"], q["rms_y_vs_case2"], q["rms_psi_vs_case2"]) <= 1.05]
    best = min(cured, key=lambda q: q["shaft_vs_case2"]) if cured else None
    rows.append(["beyond 001: a biased table stops the case-3 swinging without case 4's tracking loss",
                 ("%s: travel x%s of case 3, worst RMS x%s of case 2, shaft-speed integral x%s" % (
                     best["config"], f(best["travel_vs_case3"], 2),
                     f(max(best["rms_x_vs_case2"], best["rms_y_vs_case2"], best["rms_psi_vs_case2"]), 3),
                     f(best["shaft_vs_case2"], 2))) if best else "no biased configuration reaches travel x0.4",
                 yes(best is not None)])
    goal = sw["goal"]
    met = [swr[name] for name in sw["goal_met_by"]]
    lowest = min(met, key=lambda q: q["shaft_vs_case2"]) if met else None
    rows.append(["beyond 001: some table cuts travel to x%s of case 3 with RMS within %d %% of case 2 and shaft-speed "
                 "integral <= x%s (issue 12's goal)" % (f(goal["travel_vs_case3_max"], 2),
                                                       round(100 * (goal["rms_vs_case2_max"] - 1)),
                                                       f(goal["shaft_vs_case2_max"], 2)),
                 ("%s: travel x%s, worst RMS x%s, shaft-speed integral x%s (met by %d of %d configurations)" % (
                     lowest["config"], f(lowest["travel_vs_case3"], 3),
                     f(max(lowest["rms_x_vs_case2"], lowest["rms_y_vs_case2"], lowest["rms_psi_vs_case2"]), 3),
                     f(lowest["shaft_vs_case2"], 3), len(met), len(sw["runs"]))) if lowest else
                 "no configuration of the study meets it",
                 yes(lowest is not None)])
    pc = sw["power_objective_power_integral_change"]
    rows.append(["beyond 001: the power objective spends less power (literature: 2-5 %)",
                 "power integral %+.1f %% (case 2), %+.1f %% (case 3) against the quadratic table" % (
                     100 * pc["case2"], 100 * pc["case3"]),
                 yes(pc["case2"] < 0 and pc["case3"] < 0)])
    an = ap0["analytic"]
    rows.append(["000 eq. (4), (5): K_c = (T + T_r)/(T K T_r) = 3.332, T_c = 2 pi sqrt(T T_r) = 31.29 s",
                 "K_c = %s, T_c = %s s" % (f(an["Kc"]), f(an["Tc"], 3)),
                 yes(abs(an["Kc"] - 3.3317) < 1e-3 and abs(an["Tc"] - 31.288) < 1e-2)])
    e = ap0["error_pct"]
    rows.append(["000 §4.2: relay K_c, T_c within 2.33 % and 1.16 % of the analytic values",
                 "describing-function errors %s %% and %s %%; the exact relay oscillation itself differs from "
                 "the DF by that much" % (f(e["relay_Kc"], 2), f(e["relay_Tc"], 2)),
                 "**does not hold**: an ideal relay on this plant gives about -3.6 %/+2.5 % whatever M is "
                 "(docs/autopilot.md#describing-function-error); the paper's figures carry discretisation or "
                 "measurement effects"])
    e2 = ap2["error_pct"]
    rows.append(["000 §5: under a constant disturbance, after bias correction, errors 5.62 % and 2.21 %",
                 "with 2 deg: DF errors %s %% and %s %%; bias M0 = %s deg" % (
                     f(e2["relay_Kc"], 2), f(e2["relay_Tc"], 2), f(ap2["relay"]["bias_deg"], 3)),
                 "**does not hold** as numbers (same DF error as without disturbance, see above); the "
                 "correction itself works: M0 -> -disturbance and the cycle is restored"])
    rows.append(["000 §5: the bias correction M0 = (T1 - T2)/(T1 + T2) M restores the limit cycle",
                 "status %s, M0 = %s deg (disturbance 2 deg), period %s s vs %s s undisturbed" % (
                     ap2["relay"]["status"], f(ap2["relay"]["bias_deg"], 3), f(ap2["relay"]["period_s"], 3),
                     f(ap0["relay"]["period_s"], 3)),
                 yes(ap2["relay"]["status"] == "converged" and abs(ap2["relay"]["bias_deg"] + 2.0) < 0.05)])
    mb = ap0["error_pct"]
    rows.append(["beyond the papers: with T_r known, the exact oscillation gives K_c, T_c without DF error",
                 "model-based errors %s %% and %s %% (with disturbance %s %%, %s %%)" % (
                     f(mb["model_Kc"], 3), f(mb["model_Tc"], 3), f(e2["model_Kc"], 3), f(e2["model_Tc"], 3)),
                 yes(max(abs(mb["model_Kc"]), abs(mb["model_Tc"]), abs(e2["model_Kc"]), abs(e2["model_Tc"])) < 0.5)])
    lut_ok = all((c5[k].get("max_thrust_excess") or 0.0) <= 1e-12 for k in ("lut-direction", "lut-yaw-first"))
    yaw_best = c5["lut-yaw-first"]["psi_error_rms_while_saturated"] < c5["lut-direction"]["psi_error_rms_while_saturated"]
    rows.append(["beyond the papers: with thrust limits the table never commands more than a thruster can give, "
                 "and yaw-first keeps the heading best while saturated",
                 "max thrust excess %s (lut, both policies, case 5; %s over 10,000 random tau); RMS psi error while "
                 "saturated %s (yaw-first) vs %s (direction), exact QP %s" % (
                     f(max(c5["lut-direction"]["max_thrust_excess"], c5["lut-yaw-first"]["max_thrust_excess"])),
                     f(lim["saturation"]["max_thrust_excess"]),
                     f(c5["lut-yaw-first"]["psi_error_rms_while_saturated"]),
                     f(c5["lut-direction"]["psi_error_rms_while_saturated"]),
                     f(c5["qp-yaw-first"]["psi_error_rms_while_saturated"])),
                 yes(lut_ok and yaw_best and lim["saturation"]["max_thrust_excess"] <= 1e-12)])
    sb = max(x["suboptimality"]["max"] for x in acc["by_magnitude"])
    ss = max(x["suboptimality"]["max"] for x in accs["by_magnitude"])
    rows.append(["beyond the papers: a shell table with the same nodes is exact along every ray and far more "
                 "accurate at small demands than the box",
                 "worst sub-optimality over magnitudes 0.1 %% .. 300 %%: shells %s, box %s (x%s lower)" % (
                     f(ss), f(sb), f(sb / ss, 0)),
                 yes(ss * 100 <= sb and ss <= 1e-3)])
    r.table(["claim", "measured", "verdict"], rows)

    with open(os.path.join(a.out, "README.md"), "w", encoding="utf-8") as out:
        out.write("\n".join(r.lines) + "\n")
    print("%s/README.md: %d figures" % (a.out, len(r.figures)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
