#!/usr/bin/python3
"""sim/plot_vessel.py on two short MSS SIMosv runs (lut and pinv, 20 s): it writes the response and
thruster figures and the demanded-and-produced forces as valid PNGs and a metrics table with one row per run whose RMS x is metrics.json's
rms_error.x in the table's format. The runs use a copy of sim/scenarios/simosv.yaml in WORK_DIR with
the heading event moved from 50 s to 10 s, so that the 20-s runs include it; everything else as
committed.

usage: /usr/bin/python3 tests/sim/plot_vessel_test.py --exe PATH/thrustlut --source SOURCE_DIR --out WORK_DIR
(exit 0: passed; prints each check; exit 1 naming every failed check)
"""
import argparse
import importlib.util
import json
import os
import subprocess
import sys

import yaml

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
ALLOCATORS = ("lut", "pinv")

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
    return ok


def run(cmd, cwd):
    print("$ " + " ".join(cmd))
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600)
    if p.stdout.strip():
        print(p.stdout.rstrip())
    if p.stderr.strip():
        print(p.stderr.rstrip())
    return p


def table_rows(path):
    """The markdown table's header and data rows as lists of stripped cells."""
    with open(path, encoding="utf-8") as f:
        lines = [ln.strip() for ln in f if ln.strip().startswith("|")]
    cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]
    if len(cells) < 2 or not all(set(c) <= set("-: ") for c in cells[1]):
        return None, []
    return cells[0], cells[2:]


def short_scenario(src_path, dst_path, duration, event_t):
    """A copy of the scenario whose events (set-point changes) all happen at event_t < duration."""
    with open(src_path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    doc["duration_s"] = duration
    for e in doc.get("events", []):
        e["t"] = event_t
    doc["description"] = "%s (shortened by tests/sim/plot_vessel_test.py: %g s, events at %g s)" % (
        doc.get("description", ""), duration, event_t)
    with open(dst_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    return dst_path


def main():
    ap = argparse.ArgumentParser(description="test of sim/plot_vessel.py")
    ap.add_argument("--exe", required=True, help="the thrustlut executable")
    ap.add_argument("--source", required=True, help="the source tree (sim/, tables/)")
    ap.add_argument("--out", required=True, help="work folder (created; its plot_vessel/ is rewritten)")
    a = ap.parse_args()
    src = os.path.abspath(a.source)
    exe = os.path.abspath(a.exe)
    work = os.path.join(os.path.abspath(a.out), "plot_vessel")
    os.makedirs(work, exist_ok=True)
    vessel = os.path.join(src, "sim", "vessels", "mss-osv.yaml")
    scenario = os.path.join(src, "sim", "scenarios", "simosv.yaml")
    layout = os.path.join(src, "tables", "layouts", "mss-osv-360.yaml")
    script = os.path.join(src, "sim", "plot_vessel.py")
    for p in (exe, vessel, scenario, layout, script):
        if not os.path.exists(p):
            print("FAIL: %s: no such file" % p)
            return 1

    scenario = short_scenario(scenario, os.path.join(work, "simosv-20s.yaml"), 20, 10)
    folders = {}
    for alloc in ALLOCATORS:
        folder = os.path.join(work, "simosv-" + alloc)
        p = run([exe, "simulate", "dp", "--vessel", vessel, "--scenario", scenario, "--duration", "20",
                 "--allocator", alloc, "--out", folder, "--quiet"], work)
        if check(p.returncode == 0, "simulate dp --vessel ... --allocator %s exits 0 (got %d)" % (alloc, p.returncode)):
            folders[alloc] = folder
    if len(folders) != len(ALLOCATORS):
        print("FAILED: the simulations did not run")
        return 1

    prefix = os.path.join(work, "plot", "simosv")
    p = run([sys.executable, script] + sum((["--run", "%s=%s" % (k, v)] for k, v in folders.items()), [])
            + ["--layout", layout, "--out", prefix, "--title", "plot_vessel test"], work)
    if not check(p.returncode == 0, "plot_vessel.py exits 0 (got %d)" % p.returncode):
        print("FAILED")
        return 1

    for suffix in ("_response.png", "_thrusters.png", "_forces.png"):
        path = prefix + suffix
        if check(os.path.isfile(path), "%s exists" % path):
            with open(path, "rb") as f:
                head = f.read(64)
            check(len(head) > len(PNG_MAGIC) and head.startswith(PNG_MAGIC) and head[12:16] == b"IHDR",
                  "%s is a non-empty PNG (magic bytes and IHDR)" % os.path.basename(path))
    table = prefix + "_metrics.md"
    if check(os.path.isfile(table), "%s exists" % table):
        header, rows = table_rows(table)
        check(header is not None, "the metrics table has a header and a separator row")
        check(len(rows) == len(ALLOCATORS), "one row per run (%d rows for %d runs)" % (len(rows), len(ALLOCATORS)))
        if header and "RMS x [m]" in header and len(rows) == len(ALLOCATORS):
            spec = importlib.util.spec_from_file_location("plot_vessel", script)
            pv = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(pv)
            col = header.index("RMS x [m]")
            for row, alloc in zip(rows, ALLOCATORS):
                check(len(row) == len(header), "row %s has %d cells, as many as the header" % (row[0], len(header)))
                check(row[0].split(" ")[0] == alloc, "row order follows --run: %r is %s" % (row[0], alloc))
                with open(os.path.join(folders[alloc], "metrics.json"), encoding="utf-8") as f:
                    rms_x = json.load(f)["rms_error"]["x"]
                want = pv.format_cell("rms_x", rms_x)
                got = row[col] if col < len(row) else ""
                check(got == want, "%s: RMS x cell %r equals metrics.json's rms_error.x %r formatted (%r)" % (
                    alloc, got, rms_x, want))
                try:
                    close = abs(float(got) - rms_x) <= 0.5e-4 + 1e-12
                except ValueError:
                    close = False
                check(close, "%s: RMS x cell %r is within rounding of %r" % (alloc, got, rms_x))
        else:
            check(False, "the table has a 'RMS x [m]' column and one row per run")

    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED: %d check(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
