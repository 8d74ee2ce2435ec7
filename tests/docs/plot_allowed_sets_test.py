#!/usr/bin/python3
"""scripts/plot-allowed-sets: draws a layout with every thruster type and a forbidden zone, refuses
bad input with exit 2 naming the file and field, and its allowed-arc geometry is right.

usage: /usr/bin/python3 tests/docs/plot_allowed_sets_test.py   (exit 0: passed; prints each check)
"""
import importlib.machinery
import importlib.util
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "plot-allowed-sets")

GOOD = """\
name: test-three-types
thrusters:
  - {name: stern-360, type: azimuth-360, x: -40, y: 0, mount_angle_deg: 0, max_thrust: 600,
     forbidden_zones: [{from_deg: 72.6, to_deg: 107.4}]}
  - {name: mid-az, x: 0, y: 8, mount_angle_deg: 90, max_swing_deg: 120, max_thrust: 400,
     forbidden_zones: [{from_deg: 170, to_deg: -170}]}
  - {name: bow-tunnel, type: tunnel, x: 35, y: 0, mount_angle_deg: 90, max_thrust: 300,
     max_reverse_thrust: 200}
"""

NO_X = """\
name: test-no-x
thrusters:
  - {name: a, x: 1, y: 0, mount_angle_deg: 0, max_swing_deg: 60}
  - {name: b, y: 1, mount_angle_deg: 90, max_swing_deg: 60}
"""

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, timeout=120)


def close_mod360(a, b, tol=1e-9):
    d = (a - b) % 360.0
    return min(d, 360.0 - d) <= tol


def main():
    with tempfile.TemporaryDirectory() as tmp:
        # (1) a layout with an azimuth-360 with a zone, a wide azimuth and a tunnel draws a PNG.
        good, png = os.path.join(tmp, "good.yaml"), os.path.join(tmp, "good.png")
        with open(good, "w") as f:
            f.write(GOOD)
        r = run(good, "--out", png, "--title", "three types")
        check(r.returncode == 0, f"good layout exits 0 (got {r.returncode}; stderr {r.stderr.strip()!r})")
        data = open(png, "rb").read() if os.path.exists(png) else b""
        check(data[:8] == b"\x89PNG\r\n\x1a\n", "the output is a PNG")
        check(len(data) > 10_000, f"the PNG is bigger than 10 kB ({len(data)} bytes)")

        # (2) a thruster without x: exit 2, the message names the file and the field.
        bad = os.path.join(tmp, "no-x.yaml")
        with open(bad, "w") as f:
            f.write(NO_X)
        r = run(bad, "--out", os.path.join(tmp, "bad.png"))
        check(r.returncode == 2, f"missing x exits 2 (got {r.returncode})")
        check(bad in r.stderr and "'x'" in r.stderr, f"the message names the file and 'x': {r.stderr.strip()!r}")
        check(not os.path.exists(os.path.join(tmp, "bad.png")), "no PNG is written for bad input")

        # (3) a file that does not exist: exit 2, named.
        missing = os.path.join(tmp, "nonexistent.yaml")
        r = run(missing, "--out", os.path.join(tmp, "missing.png"))
        check(r.returncode == 2 and missing in r.stderr,
              f"a missing file exits 2 and is named (got {r.returncode}; {r.stderr.strip()!r})")

    # (4) the geometry helper, imported from the script.
    loader = importlib.machinery.SourceFileLoader("plot_allowed_sets", SCRIPT)
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)

    arcs = mod.allowed_arcs(0.0, None, [(72.6, 107.4)])
    check(len(arcs) == 1, f"azimuth-360 with one zone: one arc ({arcs})")
    if len(arcs) == 1:
        (a, b), = arcs
        check(abs((b - a) - 325.2) <= 1e-9, f"its width is 325.2 ({b - a!r})")
        check(close_mod360(a, 107.4) and close_mod360(b, 72.6 + 360.0),
              f"it runs from 107.4 to 72.6 + 360 ({a!r}, {b!r})")

    arcs = sorted(mod.allowed_arcs(90.0, 120.0, [(170.0, -170.0)]), key=lambda ab: ab[1] - ab[0], reverse=True)
    check(len(arcs) == 2, f"azimuth 90 +- 120 less the zone round 180: two arcs ({arcs})")
    if len(arcs) == 2:
        (a1, b1), (a2, b2) = arcs
        check(abs((b1 - a1) - 200.0) <= 1e-9 and abs((b2 - a2) - 20.0) <= 1e-9,
              f"widths 200 and 20 ({b1 - a1!r}, {b2 - a2!r})")
        check(close_mod360(a1, -30.0) and close_mod360(b1, 170.0), f"[-30, 170] ({a1!r}, {b1!r})")
        check(close_mod360(a2, 190.0) and close_mod360(b2, 210.0), f"[190, 210] ({a2!r}, {b2!r})")

    # Without zones: an azimuth's one sector, and an azimuth-360's full turn.
    check(mod.allowed_arcs(-120.0, 60.0) == [(-180.0, -60.0)], "azimuth without zones: mount +- swing")
    full = mod.allowed_arcs(0.0, None)
    check(len(full) == 1 and abs(full[0][1] - full[0][0] - 360.0) <= 1e-12, "azimuth-360 without zones: a full turn")

    print(f"{len(failures)} failure(s)" if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
