#!/usr/bin/env python3
"""Thin sectors (issue 19): every committed limited layout with each unit's max_swing_deg set to 0.1
(the minimum), 0.5 and 1 generates on a 13^3 grid and passes `thrustlut check`; 0.05 is refused
with exit 2, naming the file, line, unit and rule, and writes nothing.

Usage: thin_sector_test.py THRUSTLUT LAYOUT_DIR WORK_DIR
"""
import os
import re
import subprocess
import sys

LAYOUTS = ["kajiwara2009-limited", "quad-azimuth-limited", "hexa-drillship-limited"]
SWINGS = ["0.1", "0.5", "1"]


def main():
    exe, layout_dir, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    failures = []
    for name in LAYOUTS:
        text = open(os.path.join(layout_dir, name + ".yaml")).read()
        for swing in SWINGS + ["0.05"]:
            thin = re.sub(r"max_swing_deg:\s*[0-9.]+", "max_swing_deg: " + swing, text)
            assert thin != text
            path = os.path.join(work, f"{name}-{swing}.yaml")
            out = os.path.join(work, f"{name}-{swing}.h5")
            if os.path.exists(out):
                os.remove(out)
            open(path, "w").write(thin)
            gen = subprocess.run([exe, "generate", path, "--grid-points", "13", "--jobs", "2", "-q", "-o", out],
                                 capture_output=True, text=True)
            if swing == "0.05":
                want = re.compile(re.escape(path) + r":\d+: thrusters\[0\] \(\"[^\"]+\"\)\.max_swing_deg = 0\.05: "
                                  r"must be at least 0\.1")
                if gen.returncode != 2 or not want.search(gen.stderr) or os.path.exists(out):
                    failures.append(f"{name} swing 0.05: exit {gen.returncode}, {gen.stderr.strip()!r}, "
                                    f"output written: {os.path.exists(out)}")
                continue
            if gen.returncode != 0:
                failures.append(f"{name} swing {swing}: generate exit {gen.returncode}: {gen.stderr.strip()}")
                continue
            check = subprocess.run([exe, "check", out], capture_output=True, text=True)
            if check.returncode != 0 or "table OK" not in check.stdout:
                failures.append(f"{name} swing {swing}: check exit {check.returncode}:\n{check.stdout}")
            print(f"{name} swing {swing}: generated and checked")
    for f in failures:
        print("FAIL", f)
    print(f"{len(LAYOUTS)} layouts x {len(SWINGS) + 1} swings: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
