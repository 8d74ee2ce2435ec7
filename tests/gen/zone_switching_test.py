#!/usr/bin/python3
"""scripts/zone-switching on the refit MSS OSV: under the noisy demand series the stateless best
switches combinations often, the hysteresis (h = 0.05) at least 5x less often, with less azimuth
travel; a table that is not a combination set exits 2.

usage: zone_switching_test.py SCRIPT EXE SET.h5 TABLE.h5 WORK_DIR
"""
import json
import os
import subprocess
import sys


def main(script, exe, set_file, table, work):
    out = os.path.join(work, "zone-switching")
    p = subprocess.run(["/usr/bin/python3", script, set_file, "--exe", exe, "--minutes", "4", "--out", out],
                       capture_output=True, text=True)
    print(p.stdout, p.stderr)
    if p.returncode != 0:
        print("FAIL: exit", p.returncode)
        return 1
    m = json.load(open(os.path.join(out, "metrics.json")))
    s, h = m["stateless"], m["hysteresis"]
    failures = []
    if not s["switches"] >= 10:
        failures.append("the stateless best switched only %d times: the series does not cross a switch" % s["switches"])
    if not h["switches"] * 5 <= s["switches"]:
        failures.append("hysteresis %d switches against stateless %d: not 5x fewer" % (h["switches"], s["switches"]))
    if not h["azimuth_travel_rad_per_minute"] < s["azimuth_travel_rad_per_minute"]:
        failures.append("hysteresis does not reduce the azimuth travel")
    if not (s["ok_rows"] == s["rows"] and h["ok_rows"] == h["rows"]):
        failures.append("rows not ok: the series should stay inside capacity")
    bad = subprocess.run(["/usr/bin/python3", script, table, "--exe", exe], capture_output=True, text=True)
    if bad.returncode != 2 or "not a combination set" not in bad.stderr:
        failures.append("a format-2 table gave exit %d: %s" % (bad.returncode, bad.stderr.strip()))
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:6]))
