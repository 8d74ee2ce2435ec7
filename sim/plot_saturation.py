#!/usr/bin/env python3
"""Figures of thrust limits and saturation (format v2).

usage: /usr/bin/python3 sim/plot_saturation.py attainable ATTAINABLE.csv OUT.png
       /usr/bin/python3 sim/plot_saturation.py case5 OUT.png MAX_THRUST LABEL=RUN_DIR [LABEL=RUN_DIR ...]

attainable: the CSV of `thrustlut attainable` -> N = const slices of the attainable set in the X-Y
            plane and its X-N slice at Y = 0, each with the table's grid box.
case5:      `simulate dp --case 5 --out RUN_DIR` folders -> heading error and produced vs demanded
            over time per configuration, shaded where some thruster runs at max_thrust.
Needs Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def attainable(csv, out):
    rows = np.genfromtxt(csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    box = [r for r in rows if r["slice"] == "box"]
    lo, hi = box[0], box[1]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 5))
    for value in sorted({float(r["value"]) for r in rows if r["slice"] == "N"}):
        pts = np.array([(r["X"], r["Y"]) for r in rows if r["slice"] == "N" and float(r["value"]) == value])
        pts = np.vstack([pts, pts[:1]])
        ax1.plot(pts[:, 1], pts[:, 0], label="N = %.3g" % value)
    ax1.add_patch(plt.Rectangle((lo["Y"], lo["X"]), hi["Y"] - lo["Y"], hi["X"] - lo["X"], fill=False, ls="--",
                                color="grey", label="grid box"))
    ax1.set_xlabel("Y (sway, starboard)")
    ax1.set_ylabel("X (surge, forward)")
    ax1.set_title("attainable set, N = const slices")
    ax1.set_aspect("equal")
    ax1.legend(loc="lower right", fontsize=8)
    pts = np.array([(r["X"], r["N"]) for r in rows if r["slice"] == "Y"])
    pts = np.vstack([pts, pts[:1]])
    ax2.plot(pts[:, 0], pts[:, 1], color="C3", label="Y = 0")
    ax2.add_patch(plt.Rectangle((lo["X"], lo["N"]), hi["X"] - lo["X"], hi["N"] - lo["N"], fill=False, ls="--",
                                color="grey", label="grid box"))
    ax2.set_xlabel("X")
    ax2.set_ylabel("N (yaw moment)")
    ax2.set_title("attainable set, X-N slice")
    ax2.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def case5(out, runs, max_thrust):
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 2.2 * len(runs)), sharex=True, squeeze=False)
    for ax, (label, folder) in zip(axes[:, 0], runs):
        d = np.genfromtxt(os.path.join(folder, "timeseries.csv"), delimiter=",", names=True)
        with open(os.path.join(folder, "metrics.json"), encoding="utf-8") as f:
            m = json.load(f)
        err = np.arctan2(np.sin(d["psi_ref"] - d["psi"]), np.cos(d["psi_ref"] - d["psi"]))
        thrusts = np.vstack([d[name] for name in d.dtype.names if name.startswith("thrust")])
        at_limit = thrusts.max(axis=0) >= (1.0 - 1e-3) * max_thrust
        ax.fill_between(d["t"], 0, 1, where=at_limit, color="orange", alpha=0.3, step="mid",
                        transform=ax.get_xaxis_transform(), label="a thruster at max_thrust")
        ax.plot(d["t"], err, color="C0", label="psi error [rad]")
        ax.set_ylabel("psi_c - psi")
        ax.set_title("%s: RMS psi %.3f rad, saturated %.2f s" % (
            label, m["rms_error"]["psi"], m.get("time_saturated_s") or 0.0), fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main(argv):
    if len(argv) >= 3 and argv[1] == "attainable":
        attainable(argv[2], argv[3])
    elif len(argv) >= 5 and argv[1] == "case5":
        case5(argv[2], [tuple(a.split("=", 1)) for a in argv[4:]], float(argv[3]))
    else:
        print(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
