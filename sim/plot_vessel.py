#!/usr/bin/env python3
"""Figures and a metrics table of `thrustlut simulate dp --vessel` runs, one line per run.

usage: /usr/bin/python3 sim/plot_vessel.py --run LABEL=DIR [--run LABEL=DIR ...] --layout LAYOUT.yaml
                                           --out PREFIX [--title TEXT]

DIR is a folder written by `simulate dp --vessel V.yaml --scenario S.yaml --out DIR` (timeseries.csv
and metrics.json); LABEL names the run in the legends and the table (e.g. lut=runs/simosv-lut).
LAYOUT.yaml is the vessel's layout (the vessel file's `layout:`): each thruster's type (azimuth,
the default | tunnel | azimuth-360), mount_angle_deg, max_swing_deg (azimuth), max_thrust and
max_reverse_thrust (tunnel; default max_thrust). It writes
  PREFIX_response.png   x, y [m] and heading [deg] against time, each run with its reference
                        (dashed), and the track seen from above (y east across, x north up)
  PREFIX_thrusters.png  per thruster: its absolute angle (mount + theta, deg; not for a tunnel) with
                        the sector mount +- max_swing of an azimuth, and its thrust with its limits
                        (tunnel -max_reverse_thrust..max_thrust; azimuth, azimuth-360 0..max_thrust)
  PREFIX_forces.png     per axis (X, Y, N) the force the controller demanded (thin) and the force
                        the allocator's returned commands produce (thick), each run in its colour,
                        with the failure time of runs that have one (dotted): where they part, the
                        allocator could not give the demand and says so (anti-windup uses it)
  PREFIX_metrics.md     a markdown table, one row per run (format_cell gives each cell's format)
The output is deterministic (no dates in the PNGs). Bad input exits 2 with a message.
Needs Debian's python3-matplotlib, python3-numpy and python3-yaml (run with /usr/bin/python3).
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

TYPES = ("azimuth", "tunnel", "azimuth-360", "fixed")
AXIAL = ("tunnel", "fixed")  # thrust on the mount axis, no angle
PNG_METADATA = {"Software": None}  # no version or date in the PNG: the same runs give the same bytes


class InputError(Exception):
    """Bad input; the message says which file and what."""


# ---------------------------------------------------------------------------- input
def parse_run(spec):
    if "=" not in spec:
        raise InputError("--run %r: expected LABEL=DIR" % spec)
    label, folder = spec.split("=", 1)
    if not label or not folder:
        raise InputError("--run %r: expected LABEL=DIR with both parts non-empty" % spec)
    return label, folder


def load_run(label, folder):
    csv_path = os.path.join(folder, "timeseries.csv")
    metrics_path = os.path.join(folder, "metrics.json")
    for p in (csv_path, metrics_path):
        if not os.path.isfile(p):
            raise InputError("run %s: %s: no such file (a `simulate dp --vessel --out` folder?)" % (label, p))
    data = np.genfromtxt(csv_path, delimiter=",", names=True)
    if data.ndim != 1 or data.size < 2:
        raise InputError("run %s: %s: fewer than two rows" % (label, csv_path))
    with open(metrics_path, encoding="utf-8") as f:
        metrics = json.load(f)
    names = set(data.dtype.names)
    missing = [c for c in ("t", "x_ref", "y_ref", "psi_ref", "x", "y", "psi") if c not in names]
    if missing:
        raise InputError("run %s: %s: missing columns %s" % (label, csv_path, ", ".join(missing)))
    n = 0
    while "thrust%d" % (n + 1) in names:
        n += 1
    return {"label": label, "folder": folder, "data": data, "metrics": metrics, "n": n}


def _number(path, where, t, key, default=None):
    if key not in t:
        if default is None:
            raise InputError("%s: %s: missing field '%s'" % (path, where, key))
        return default
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError("%s: %s.%s = %r: must be a finite number" % (path, where, key, v))
    return float(v)


def load_layout(path):
    """The layout's thrusters: [{name, type, mount, swing (azimuth), max_thrust, reverse (tunnel)}]."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise InputError("%s: cannot read: %s" % (path, e.strerror))
    except yaml.YAMLError as e:
        raise InputError(("%s: YAML error: %s" % (path, e)).replace("\n", " "))
    units = doc.get("thrusters") if isinstance(doc, dict) else None
    if not isinstance(units, list) or not units:
        raise InputError("%s: field 'thrusters': must be a non-empty list" % path)
    out = []
    for i, t in enumerate(units):
        if not isinstance(t, dict):
            raise InputError("%s: thrusters[%d]: must be a map" % (path, i))
        name = str(t.get("name", "#%d" % (i + 1)))
        where = 'thrusters[%d] ("%s")' % (i, name)
        kind = t.get("type", "azimuth")
        if kind not in TYPES:
            raise InputError("%s: %s.type = %r: must be one of %s" % (path, where, kind, ", ".join(TYPES)))
        u = {"name": name, "type": kind, "mount": _number(path, where, t, "mount_angle_deg"),
             "max_thrust": _number(path, where, t, "max_thrust", float("nan")), "swing": None, "reverse": None}
        if kind == "azimuth":
            u["swing"] = _number(path, where, t, "max_swing_deg")
        if kind == "tunnel":
            u["reverse"] = _number(path, where, t, "max_reverse_thrust", u["max_thrust"])
        if kind == "fixed":
            u["reverse"] = 0.0
        out.append(u)
    return out


# ---------------------------------------------------------------------------- figures
def same_reference(runs, key):
    first = runs[0]["data"][key]
    return all(r["data"][key].shape == first.shape and np.allclose(r["data"][key], first, rtol=0, atol=1e-9)
               for r in runs[1:])


def plot_reference(ax, runs, key, scale=1.0):
    """The reference dashed: once in black when every run has the same, else each in its run's colour."""
    if same_reference(runs, key):
        ax.plot(runs[0]["data"]["t"], scale * runs[0]["data"][key], "k--", lw=1.0, label="reference")
    else:
        for i, r in enumerate(runs):
            ax.plot(r["data"]["t"], scale * r["data"][key], "--", color="C%d" % i, lw=0.9,
                    label="reference (%s)" % r["label"])


def plot_response(runs, title, path):
    fig = plt.figure(figsize=(12, 7.5))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.6, 1])
    axes = [fig.add_subplot(grid[0, 0])]
    axes += [fig.add_subplot(grid[k, 0], sharex=axes[0]) for k in (1, 2)]
    track = fig.add_subplot(grid[:, 1])
    deg = 180.0 / math.pi
    for ax, (ref, resp, scale, unit) in zip(axes, [("x_ref", "x", 1.0, "x (north) [m]"),
                                                  ("y_ref", "y", 1.0, "y (east) [m]"),
                                                  ("psi_ref", "psi", deg, "heading [deg]")]):
        plot_reference(ax, runs, ref, scale)
        for i, r in enumerate(runs):
            ax.plot(r["data"]["t"], scale * r["data"][resp], color="C%d" % i, lw=1.2, label=r["label"])
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    # The track from above: east (y) across the page, north (x) up.
    d0 = runs[0]["data"]
    if same_reference(runs, "x_ref") and same_reference(runs, "y_ref"):
        track.plot(d0["y_ref"], d0["x_ref"], "k--", lw=1.0, label="reference")
    else:
        for i, r in enumerate(runs):
            track.plot(r["data"]["y_ref"], r["data"]["x_ref"], "--", color="C%d" % i, lw=0.9)
    for i, r in enumerate(runs):
        d = r["data"]
        track.plot(d["y"], d["x"], color="C%d" % i, lw=1.2, label=r["label"])
        track.plot(d["y"][-1], d["x"][-1], "s", color="C%d" % i, ms=5)
    track.plot(d0["y"][0], d0["x"][0], "ko", ms=6, mfc="none", label="start")
    track.plot(d0["y_ref"][-1], d0["x_ref"][-1], "kx", ms=8, label="reference at the end")
    track.set_xlabel("y (east) [m]")
    track.set_ylabel("x (north) [m]")
    track.set_aspect("equal", adjustable="datalim")
    track.set_title("track (squares: end)", fontsize=10)
    track.grid(alpha=0.3)
    track.legend(loc="best", fontsize=8)
    fig.suptitle(title + ": position and heading")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata=PNG_METADATA)
    plt.close(fig)
    return path


def plot_forces(runs, title, path):
    fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True)
    for ax, (cmd, prod, unit) in zip(axes, [("X_cmd", "X_prod", "X"), ("Y_cmd", "Y_prod", "Y"),
                                            ("N_cmd", "N_prod", "N")]):
        for i, r in enumerate(runs):
            d = r["data"]
            if cmd not in d.dtype.names or prod not in d.dtype.names:
                raise InputError("run %s: timeseries.csv has no %s, %s columns" % (r["label"], cmd, prod))
            ax.plot(d["t"], d[cmd], color="C%d" % i, lw=0.7, alpha=0.6, label="%s: demanded" % r["label"])
            ax.plot(d["t"], d[prod], color="C%d" % i, lw=1.6, label="%s: produced" % r["label"])
            failure = r["metrics"].get("failure") or {}
            if "t_s" in failure:
                ax.axvline(failure["t_s"], color="C%d" % i, ls=":", lw=1.0)
        ax.set_ylabel(unit + " (layout's units)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7, ncol=2)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title + ": demanded and produced force")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata=PNG_METADATA)
    plt.close(fig)
    return path


def plot_thrusters(runs, layout, title, path):
    n = len(layout)
    deg = 180.0 / math.pi
    fig, ax = plt.subplots(n, 2, figsize=(12, 2.3 * n + 1.0), sharex=True, squeeze=False)
    for i, u in enumerate(layout):
        k = i + 1
        a_ang, a_thr = ax[i, 0], ax[i, 1]
        if u["type"] in AXIAL:
            a_ang.text(0.5, 0.5, "%s: %s, fixed axis at %g deg" % (u["name"], u["type"], u["mount"]),
                       transform=a_ang.transAxes, ha="center", va="center", fontsize=9)
            a_ang.set_frame_on(False)
            a_ang.set_yticks([])
            a_ang.tick_params(axis="x", length=0)
        else:
            for j, r in enumerate(runs):
                a_ang.plot(r["data"]["t"], u["mount"] + deg * r["data"]["theta%d" % k], color="C%d" % j,
                           lw=1.0, label=r["label"])
            if u["type"] == "azimuth":
                for sign in (1, -1):
                    a_ang.axhline(u["mount"] + sign * u["swing"], color="r", ls="--", lw=0.9)
                note = "sector %g +- %g deg" % (u["mount"], u["swing"])
            else:
                note = "360 deg, angle unwrapped"
            a_ang.set_ylabel("%s\nangle [deg]" % u["name"], fontsize=9)
            a_ang.text(0.01, 0.92, note, transform=a_ang.transAxes, fontsize=8, va="top")
        for j, r in enumerate(runs):
            a_thr.plot(r["data"]["t"], r["data"]["thrust%d" % k], color="C%d" % j, lw=1.0, label=r["label"])
        lo = -u["reverse"] if u["type"] in AXIAL else 0.0
        for v in (lo, u["max_thrust"]):
            if math.isfinite(v):
                a_thr.axhline(v, color="r", ls="--", lw=0.9)
        a_thr.set_ylabel("%s\nthrust" % u["name"], fontsize=9)
    ax[0, 1].legend(loc="upper right", fontsize=8)
    for i, u in enumerate(layout):
        for a in ax[i] if u["type"] not in AXIAL else ax[i, 1:]:
            a.grid(alpha=0.3)
    for a in ax[-1]:
        a.set_xlabel("t [s]")
    fig.suptitle(title + ": thruster angles (absolute) and thrust (red: limits)")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata=PNG_METADATA)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- table
def format_cell(key, v):
    """The table's format of each column (tests compare against it)."""
    if v is None:
        return "-"
    if key == "sector_excess_deg":
        return "never" if v <= 0 else "%.3f" % v
    if key == "alloc_us" and abs(v) >= 100:
        return "%.0f" % v
    spec = {"rms_x": "%.4f", "rms_y": "%.4f", "rms_psi_deg": "%.4f", "pos_max": "%.3f", "psi_max_deg": "%.3f",
            "saturated": "%.2f", "slew": "%.2f", "travel": "%.2f", "energy": "%.4g", "alloc_us": "%.3g",
            "thrust_excess": "%.3g"}[key]
    return spec % v


HEADER = ["allocator", "RMS x [m]", "RMS y [m]", "RMS psi [deg]", "max position error [m]",
          "max heading error [deg]", "time saturated [s]", "slew-limited [s]", "azimuth travel [rad]",
          "energy", "allocation time mean / max [µs]", "max sector excess [deg]", "max thrust excess"]


def table_row(label, m):
    deg = 180.0 / math.pi
    get = lambda *keys: _get(m, keys)  # noqa: E731
    name = label if m.get("allocator") in (None, label) else "%s (%s)" % (label, m["allocator"])
    alloc = m.get("allocation_time_per_step_s") or {}
    scale = lambda v, s: None if v is None else v * s  # noqa: E731
    return [name,
            format_cell("rms_x", get("rms_error", "x")),
            format_cell("rms_y", get("rms_error", "y")),
            format_cell("rms_psi_deg", scale(get("rms_error", "psi"), deg)),
            format_cell("pos_max", get("position_error_max_m")),
            format_cell("psi_max_deg", scale(get("heading_error_max_rad"), deg)),
            format_cell("saturated", get("time_saturated_s")),
            format_cell("slew", get("slew_limited_time_s")),
            format_cell("travel", get("azimuth_travel_total_rad")),
            format_cell("energy", get("energy")),
            "%s / %s" % (format_cell("alloc_us", scale(alloc.get("mean"), 1e6)),
                         format_cell("alloc_us", scale(alloc.get("max"), 1e6))),
            format_cell("sector_excess_deg", scale(get("max_sector_excess_actual_rad"), deg)),
            format_cell("thrust_excess", get("max_thrust_excess"))]


def _get(m, keys):
    for k in keys:
        if not isinstance(m, dict) or k not in m:
            return None
        m = m[k]
    return m


def write_table(runs, path):
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    for r in runs:
        lines.append("| " + " | ".join(table_row(r["label"], r["metrics"])) + " |")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return path


# ---------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", required=True, metavar="LABEL=DIR",
                    help="a `simulate dp --vessel --out` folder and its label (repeatable)")
    ap.add_argument("--layout", required=True, help="the vessel's layout YAML")
    ap.add_argument("--out", required=True, metavar="PREFIX", help="writes PREFIX_response.png, "
                    "PREFIX_thrusters.png, PREFIX_forces.png and PREFIX_metrics.md")
    ap.add_argument("--title", help="figure title (default: the vessel and scenario of the first run)")
    a = ap.parse_args(argv)
    try:
        runs = [load_run(*parse_run(s)) for s in a.run]
        labels = [r["label"] for r in runs]
        if len(set(labels)) != len(labels):
            raise InputError("--run: labels must differ (%s)" % ", ".join(labels))
        layout = load_layout(a.layout)
        for r in runs:
            if r["n"] != len(layout):
                raise InputError("run %s: %d thrusters in timeseries.csv, %d in %s" % (
                    r["label"], r["n"], len(layout), a.layout))
    except InputError as e:
        sys.stderr.write("plot_vessel.py: %s\n" % e)
        return 2
    m0 = runs[0]["metrics"]
    title = a.title or "%s, scenario %s" % (m0.get("vessel", "vessel"), m0.get("scenario", "?"))
    folder = os.path.dirname(a.out)
    if folder:
        os.makedirs(folder, exist_ok=True)
    print(plot_response(runs, title, a.out + "_response.png"))
    print(plot_thrusters(runs, layout, title, a.out + "_thrusters.png"))
    try:
        print(plot_forces(runs, title, a.out + "_forces.png"))
    except InputError as e:
        sys.stderr.write("plot_vessel.py: %s\n" % e)
        return 2
    print(write_table(runs, a.out + "_metrics.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
