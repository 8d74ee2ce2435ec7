#!/usr/bin/python3
"""Runs the GNU Octave snippet of docs/formats.md on a generated table and compares its thrusts and
swing angles with the same node read by h5py.

usage: octave_snippet_test.py DOCS/formats.md TABLE.h5
Exit 77 (ctest: skipped) when octave-cli or h5copy is not installed (scripts/install-deps installs
both: Debian octave and hdf5-tools).
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

# Octave prints 5 significant digits by default: compare to that.
TOLERANCE = 1e-4


def main(doc, table):
    for tool in ("octave-cli", "h5copy"):
        if shutil.which(tool) is None:
            print("SKIP: %s not installed (scripts/install-deps installs it)" % tool)
            return 77
    text = open(doc, encoding="utf-8").read()
    m = re.search(r"<!-- octave-snippet -->\s*```sh\n(.*?)```\s*```matlab\n(.*?)```\s*<!-- /octave-snippet -->", text, re.S)
    if not m:
        print("FAIL: no octave-snippet block (sh, then matlab) in " + doc)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(table, os.path.join(tmp, "kajiwara2009.h5"))
        for line in m.group(1).strip().splitlines():
            subprocess.run(line, shell=True, cwd=tmp, check=True)
        r = subprocess.run(["octave-cli", "--no-gui", "--no-init-file", "-q", "--eval", m.group(2)], cwd=tmp,
                           capture_output=True, text=True)
    print(r.stdout, r.stderr)
    def values(name):
        mm = re.search(name + r" =\s*\n\s*\n((?:\s*-?[0-9.e+-]+\s*\n)+)", r.stdout)
        return np.array([float(v) for v in mm.group(1).split()]) if mm else None
    thrust, swing = values("thrust"), values("swing")
    if thrust is None or swing is None:
        print("FAIL: the Octave snippet printed no thrust/swing values")
        return 1
    with h5py.File(table, "r") as f:
        X, N = f["grid/X"][...], f["grid/N"][...]
        T = f["table/T"][len(X) - 1, 0, (len(N) + 1) // 2 - 1].reshape(-1, 2)
    want_thrust, want_swing = np.hypot(T[:, 0], T[:, 1]), np.arctan2(T[:, 1], T[:, 0])
    print("h5py:   thrust", want_thrust, "swing", want_swing)
    if len(thrust) != len(want_thrust) or np.max(np.abs(thrust - want_thrust)) > TOLERANCE * max(1.0, np.max(want_thrust)) \
            or np.max(np.abs(swing - want_swing)) > TOLERANCE * np.pi:
        print("FAIL: Octave and h5py disagree")
        return 1
    print("Octave snippet agrees with h5py")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
