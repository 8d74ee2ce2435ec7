#!/usr/bin/env python3
"""Units do not change the verdicts (docs/allocation.md#scales).

For every committed layout (tables/layouts/*.yaml) this makes two copies in other units, generates
the three on a small grid and runs `thrustlut check` and `check --accuracy --json` on each:

  small: positions x 1, forces x 1e-3 (a layout in MN instead of kN);
  large: positions x 100, forces x 1e5 (moments therefore x 1e7).

A force scales x, y, max_thrust, max_reverse_thrust, idle_thrust, thrust_coefficient (T = k n^2 with n unchanged), the
objective's bias level and the grid's X and Y; N scales with force x length. Angles, weights,
patterns (normalised when used) and point counts do not change.

Asserted: each `check` exits 0 and passes every item; the copies pass the same items as the
original; `check --accuracy` gives the same figures to round-off: the sub-optimality summary and the
per-magnitude rows (relative difference <= FIGURE_TOLERANCE, or both below FIGURE_FLOOR, where a
figure is itself round-off), and the same sample counts (saturated, infeasible).

Usage: scaled_units_test.py THRUSTLUT_EXE LAYOUT_DIR WORK_DIR [layout names ...]
"""
import json
import math
import os
import shutil
import subprocess
import sys

import yaml

SCALES = {"small": (1.0, 1e-3), "large": (100.0, 1e5)}
# Accuracy figures are ratios computed from the same seeded sample; scaling changes them only by
# the round-off of the solves and the blend (measured ~1e-12 relative): 1e-6 leaves a wide margin and
# still catches any unit-dependent tolerance, which moves a figure by orders of magnitude.
FIGURE_TOLERANCE = 1e-6
# Below this a figure is round-off itself (a force error of 1e-16 against 3e-16) and not compared.
FIGURE_FLOOR = 1e-9
# Small grids keep each generation to seconds: points per box axis, face points and shells.
BOX_POINTS = 7
FACE_POINTS = 7
SHELLS = 4
SAMPLES = 400


def scaled_layout(doc, length, force):
    doc = json.loads(json.dumps(doc))
    doc["name"] = doc["name"] + "-units"
    for t in doc["thrusters"]:
        t["x"] = t.get("x", 0.0) * length
        t["y"] = t.get("y", 0.0) * length
        for key in ("max_thrust", "idle_thrust", "thrust_coefficient", "max_reverse_thrust"):
            if key in t:
                t[key] = t[key] * force
    grid = doc.get("grid", {})
    for axis, unit in (("X", force), ("Y", force), ("N", force * length)):
        a = grid.get(axis)
        if a is None:
            continue
        for key in ("min", "max"):
            if key in a:
                a[key] = a[key] * unit
    objective = doc.get("objective")
    if isinstance(objective, dict) and "bias" in objective:
        objective["bias"] = objective["bias"] * force
    return doc


def small_grid(doc):
    if "grid" not in doc and all("max_thrust" in t for t in doc["thrusters"]):
        # A fully limited layout naming no grid gets capacity shells (docs/formats.md): the same kind, small.
        doc["grid"] = {"kind": "shells", "radial": "capacity-fraction", "face_points": FACE_POINTS, "shells": SHELLS}
        return doc
    grid = doc.setdefault("grid", {})
    if grid.get("kind") == "shells":
        grid["face_points"] = FACE_POINTS
        if "shells" in grid:
            grid["shells"] = SHELLS
    else:
        for axis in ("X", "Y", "N"):
            grid.setdefault(axis, {})["points"] = BOX_POINTS
    return doc


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def verdicts(text):
    """(PASS/FAIL, item label) of each check line, the label without its figures."""
    out = []
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("PASS") or s.startswith("FAIL"):
            label = s[4:].split(":")[0].strip()
            out.append((s[:4], label))
    return out


def figures(acc):
    """The accuracy figures that must not depend on units, flattened to name -> value."""
    if "tables" in acc:
        # A combination set (forbidden zones): sub-optimality per magnitude against the enumerated
        # optimum, with and without hysteresis, and the combination switches along the series.
        f = {}
        for row in acc["by_magnitude"]:
            m = row["magnitude"]
            # (The switch counts are not compared: a demand within round-off of a switching
            # boundary may fall on either side in another unit system.)
            for k in ("samples", "saturated"):
                f[f"m={m}.{k}"] = row[k]
            for k in ("suboptimality_mean", "suboptimality_p99", "suboptimality_max", "hysteresis_max"):
                f[f"m={m}.{k}"] = row[k]
        return f
    f = {
        "suboptimality.mean": acc["suboptimality"]["mean"],
        "suboptimality.p99": acc["suboptimality"]["p99"],
        "suboptimality.max": acc["suboptimality"]["max"],
        "max_relative_force_error": acc["max_relative_force_error"],
        "infeasible_samples": acc["infeasible_samples"],
    }
    for row in acc["by_magnitude"]:
        m = row["magnitude"]
        f[f"m={m}.samples"] = row["samples"]
        f[f"m={m}.saturated"] = row["saturated"]
        for k in ("mean", "p99", "max"):
            f[f"m={m}.suboptimality.{k}"] = row["suboptimality"][k]
    sat = acc.get("saturation")
    if sat:
        f["saturation.table_saturated_samples"] = sat["table_saturated_samples"]
        f["saturation.exact_saturated_samples"] = sat["exact_saturated_samples"]
        for k in ("mean", "p99", "max"):
            f[f"saturation.force_error.{k}"] = sat["force_error"][k]
    return f


def same(a, b):
    if isinstance(a, int) and isinstance(b, int):
        return a == b
    if abs(a) < FIGURE_FLOOR and abs(b) < FIGURE_FLOOR:
        return True
    return abs(a - b) <= FIGURE_TOLERANCE * max(abs(a), abs(b))


def main():
    exe, layout_dir, work = sys.argv[1], sys.argv[2], sys.argv[3]
    names = sys.argv[4:] or sorted(f[:-5] for f in os.listdir(layout_dir) if f.endswith(".yaml"))
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    failures = []
    for name in names:
        base = small_grid(yaml.safe_load(open(os.path.join(layout_dir, name + ".yaml"))))
        variants = {"original": base}
        for label, (length, force) in SCALES.items():
            variants[label] = scaled_layout(base, length, force)
        results = {}
        for label, doc in variants.items():
            path = os.path.join(work, f"{name}-{label}.yaml")
            with open(path, "w") as fh:
                yaml.safe_dump(doc, fh, sort_keys=False)
            table = path[:-5] + ".h5"
            # One table per layout (a layout with redundancy_groups would give its failure set).
            g = run([exe, "generate", path, "--no-failure-tables", "-o", table, "--quiet"])
            if g.returncode != 0:
                failures.append(f"{name} ({label}): generate exited {g.returncode}: {g.stdout.strip()[-400:]}")
                continue
            c = run([exe, "check", table])
            v = verdicts(c.stdout)
            if c.returncode != 0 or any(p == "FAIL" for p, _ in v):
                bad = [line.strip() for line in c.stdout.splitlines() if line.strip().startswith("FAIL")]
                failures.append(f"{name} ({label}): check exited {c.returncode}: {'; '.join(bad) or c.stdout[-300:]}")
            # stdout only: a layout's warnings (stderr; mss-osv's lopsided box, say) are not JSON.
            a = subprocess.run([exe, "check", table, "--accuracy", "--json", "--samples", str(SAMPLES)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                acc = json.loads(a.stdout)
            except json.JSONDecodeError:
                failures.append(f"{name} ({label}): check --accuracy printed no JSON (exit {a.returncode}): {a.stdout[-300:]}")
                continue
            results[label] = (v, figures(acc))
        if "original" not in results:
            continue
        v0, f0 = results["original"]
        for label in SCALES:
            if label not in results:
                continue
            v, f = results[label]
            if v != v0:
                diff = [f"{a[0]} here, {b[0]} in the original: {a[1]}" for a, b in zip(v, v0) if a != b]
                if len(v) != len(v0):
                    diff.append(f"{len(v)} items here, {len(v0)} in the original")
                failures.append(f"{name} ({label}): check verdicts differ: {'; '.join(diff)}")
            for key, value in f0.items():
                if not same(value, f[key]):
                    failures.append(f"{name} ({label}): {key} = {f[key]!r}, original {value!r}")
        status = "ok" if not [x for x in failures if x.startswith(name + " ")] else "FAILED"
        print(f"{name}: {status} ({', '.join(results)})")
    for f in failures:
        print("FAIL", f)
    print(f"{len(names)} layouts x {1 + len(SCALES)} unit systems: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
