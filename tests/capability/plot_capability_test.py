#!/usr/bin/python3
"""capability/plot_capability.py on synthetic capability.json files (36 headings, an intact curve, two
redundancy groups and the WCSF as their per-heading minimum): it writes a valid PNG of plausible size,
the same bytes on two runs, also with --groups; bad input (no "wcsf", a list of the wrong length, a
negative or non-finite speed, a heading 360 or out of order) exits 2 naming the file and the key, writes
nothing and leaves an existing output byte for byte as it was; the plot's orientation is the DP
convention (a curve that is 0 except at 90 deg, weather from starboard, is drawn right of one that is
0 except at 270 deg; 0 deg above 180 deg); a curve that reaches max_speed_m_s says so in its label.
With --utilisation it also writes the utilisation figure (valid, reproducible; bad utilisation exits
2 naming the key and writes neither figure); without matplotlib it exits 3.

usage: /usr/bin/python3 tests/capability/plot_capability_test.py --script PATH/plot_capability.py [--out WORK_DIR]
                                                                 [unittest arguments]
(WORK_DIR: kept for inspection, its plot_capability/ is rewritten; default a temporary folder, removed)
(exit 0: passed; exit 1: a test failed, unittest names it)
"""
import argparse
import importlib.util
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import numpy as np  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
HEADINGS = list(range(0, 360, 10))
CAP = 50.0
INTACT_RGB = np.array([0x1F, 0x77, 0xB4]) / 255.0  # matplotlib's C0, the intact curve

SCRIPT = None  # set by main() from --script
WORK = None  # set by main(): the work folder


def synthetic():
    """A capability.json: intact capped at the bow, groups "bow" and "stern-port", wcsf their minimum."""
    intact = [min(CAP, 22.0 + 30.0 * math.cos(math.radians(h)) ** 2) for h in HEADINGS]
    intact[0] = CAP  # the search's cap: "at least 50 m/s"
    groups = {"bow": [round(0.75 * v, 1) for v in intact],
              "stern-port": [round(v * (0.65 + 0.25 * math.sin(math.radians(h))), 1) for v, h in zip(intact, HEADINGS)]}
    wcsf = [min(a, b) for a, b in zip(groups["bow"], groups["stern-port"])]
    limiting = ["bow" if a <= b else "stern-port" for a, b in zip(groups["bow"], groups["stern-port"])]
    return {"layout": "mss-osv-360", "environment": "osv-capability.yaml", "dynamic_allowance": 1.25,
            "thrust_reserve": 0.0, "resolution_m_s": 0.1, "max_speed_m_s": CAP, "headings_deg": list(HEADINGS),
            "intact": intact, "groups": groups, "wcsf": wcsf, "wcsf_group": limiting,
            "summary": {"intact_bow_min_m_s": min(intact[:4] + intact[-3:]), "intact_min_m_s": min(intact),
                        "wcsf_bow_min_m_s": min(wcsf[:4] + wcsf[-3:]), "wcsf_min_m_s": min(wcsf),
                        "text": "synthetic: intact >= %.1f m/s, WCSF >= %.1f m/s" % (min(intact), min(wcsf))}}


def spike(at_deg, value=20.0):
    """A capability.json whose curves are all 0 except the intact one at heading at_deg."""
    doc = synthetic()
    zeros = [0.0] * len(HEADINGS)
    doc["intact"] = [value if h == at_deg else 0.0 for h in HEADINGS]
    doc["groups"] = {"bow": list(zeros), "stern-port": list(zeros)}
    doc["wcsf"] = list(zeros)
    doc["summary"]["text"] = "spike"  # the same text for every spike: only the curve differs
    return doc


def png_size(path):
    """(width, height) from the PNG's IHDR, or None when path is not a PNG."""
    with open(path, "rb") as f:
        head = f.read(24)
    if len(head) < 24 or not head.startswith(PNG_MAGIC) or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def load_module():
    """The script imported as a module (for its functions)."""
    spec = importlib.util.spec_from_file_location("plot_capability", SCRIPT)
    pc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pc)
    return pc


class PlotCapabilityTest(unittest.TestCase):
    def setUp(self):
        self.dir = os.path.join(WORK, self.id().rsplit(".", 1)[-1])
        shutil.rmtree(self.dir, ignore_errors=True)
        os.makedirs(self.dir)

    def write_json(self, doc, name="capability.json"):
        path = os.path.join(self.dir, name)
        with open(path, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=1)
        return path

    def plot(self, cap_json, out, *extra):
        p = subprocess.run([sys.executable, SCRIPT, cap_json, "-o", out] + list(extra),
                           capture_output=True, text=True, timeout=300)
        return p

    def plot_ok(self, cap_json, out, *extra):
        p = self.plot(cap_json, out, *extra)
        self.assertEqual(p.returncode, 0, "plot_capability.py %s exits 0; stderr: %s" % (" ".join(extra), p.stderr))
        return out

    def assert_plausible_png(self, path):
        self.assertTrue(os.path.isfile(path), "%s exists" % path)
        size = png_size(path)
        self.assertIsNotNone(size, "%s is a PNG (magic bytes and IHDR)" % path)
        w, h = size
        self.assertTrue(600 <= w <= 4000 and 500 <= h <= 4000, "%s is %d x %d pixels" % (path, w, h))
        n = os.path.getsize(path)
        self.assertTrue(20000 <= n <= 5000000, "%s has %d bytes" % (path, n))
        self.assertEqual(read_bytes(path)[-12:-4], b"\x00\x00\x00\x00IEND", "%s ends with IEND" % path)

    def no_temporaries(self, folder):
        left = [f for f in os.listdir(folder) if f.endswith(".tmp")]
        self.assertEqual(left, [], "no temporary file left in %s" % folder)

    # ------------------------------------------------------------------ good input
    def test_png_valid_and_deterministic(self):
        src = self.write_json(synthetic())
        a = self.plot_ok(src, os.path.join(self.dir, "new", "folder", "a.png"))  # the folder is created
        b = self.plot_ok(src, os.path.join(self.dir, "b.png"))
        self.assert_plausible_png(a)
        self.assertEqual(read_bytes(a), read_bytes(b), "two runs give the same bytes")
        self.assertNotIn(b"Software", read_bytes(a), "no Software (version) chunk in the PNG")
        umask = os.umask(0)
        os.umask(umask)
        self.assertEqual(os.stat(b).st_mode & 0o777, 0o666 & ~umask, "the PNG's mode follows the umask")
        self.no_temporaries(self.dir)

    def test_groups(self):
        src = self.write_json(synthetic())
        plain = self.plot_ok(src, os.path.join(self.dir, "plain.png"))
        g1 = self.plot_ok(src, os.path.join(self.dir, "g1.png"), "--groups")
        g2 = self.plot_ok(src, os.path.join(self.dir, "g2.png"), "--groups")
        self.assert_plausible_png(g1)
        self.assertEqual(read_bytes(g1), read_bytes(g2), "two --groups runs give the same bytes")
        self.assertNotEqual(read_bytes(g1), read_bytes(plain), "--groups draws more than without")

    def test_existing_output_replaced(self):
        src = self.write_json(synthetic())
        out = os.path.join(self.dir, "out.png")
        with open(out, "wb") as f:
            f.write(b"old contents")
        self.plot_ok(src, out)
        self.assert_plausible_png(out)
        self.no_temporaries(self.dir)

    # ------------------------------------------------------------------ bad input
    def bad_cases(self):
        """(what, the edited document, the key the message must name)."""
        def edit(f):
            doc = synthetic()
            f(doc)
            return doc
        n = len(HEADINGS)
        return [
            ("no wcsf", edit(lambda d: d.pop("wcsf")), "'wcsf'"),
            ("no headings_deg", edit(lambda d: d.pop("headings_deg")), "'headings_deg'"),
            ("no summary.text", edit(lambda d: d["summary"].pop("text")), "'summary.text'"),
            ("intact one value short", edit(lambda d: d["intact"].pop()), "'intact'"),
            ("a group one value long", edit(lambda d: d["groups"]["stern-port"].append(1.0)), "'groups.stern-port'"),
            ("wcsf_group one short", edit(lambda d: d["wcsf_group"].pop()), "'wcsf_group'"),
            ("negative speed", edit(lambda d: d["wcsf"].__setitem__(5, -0.5)), "'wcsf[5]'"),
            ("NaN speed", edit(lambda d: d["groups"]["bow"].__setitem__(7, float("nan"))), "'groups.bow[7]'"),
            ("speed above the cap", edit(lambda d: d["intact"].__setitem__(3, CAP + 1)), "'intact[3]'"),
            ("string speed", edit(lambda d: d["intact"].__setitem__(2, "12")), "'intact[2]'"),
            ("a heading 360", edit(lambda d: d["headings_deg"].__setitem__(n - 1, 360)),
             "'headings_deg[%d]'" % (n - 1)),
            ("a negative heading", edit(lambda d: d["headings_deg"].__setitem__(0, -10)), "'headings_deg[0]'"),
            ("headings not increasing", edit(lambda d: d["headings_deg"].__setitem__(4, 30)), "'headings_deg[4]'"),
        ]

    def test_bad_input_exits_2_and_keeps_output(self):
        good = self.write_json(synthetic(), "good.json")
        out = self.plot_ok(good, os.path.join(self.dir, "capability.png"))
        before = read_bytes(out)
        for what, doc, key in self.bad_cases():
            with self.subTest(what):
                with open(out, "wb") as f:  # as it was, even if an earlier case failed and replaced it
                    f.write(before)
                src = self.write_json(doc, "bad.json")
                p = self.plot(src, out)
                self.assertEqual(p.returncode, 2, "%s: exit 2 (stderr: %s)" % (what, p.stderr))
                self.assertIn(src, p.stderr, "%s: the message names the file" % what)
                self.assertIn(key, p.stderr, "%s: the message names the key %s" % (what, key))
                self.assertEqual(len(p.stderr.strip().splitlines()), 1, "%s: a one-line message" % what)
                self.assertEqual(read_bytes(out), before, "%s: the existing output is untouched" % what)
                fresh = os.path.join(self.dir, "never.png")
                p = self.plot(src, fresh)
                self.assertEqual(p.returncode, 2, "%s: exit 2 without an existing output" % what)
                self.assertFalse(os.path.exists(fresh), "%s: no output written" % what)
        self.no_temporaries(self.dir)

    def test_not_json_and_no_file(self):
        bad = os.path.join(self.dir, "bad.json")
        with open(bad, "w", encoding="utf-8") as f:
            f.write("{\"layout\": ")
        for src in (bad, os.path.join(self.dir, "missing.json")):
            p = self.plot(src, os.path.join(self.dir, "x.png"))
            self.assertEqual(p.returncode, 2, "%s: exit 2 (stderr: %s)" % (src, p.stderr))
            self.assertIn(src, p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "x.png")))

    def test_failed_write_leaves_no_temporary(self):
        src = self.write_json(synthetic())
        out = os.path.join(self.dir, "a-folder.png")
        os.makedirs(os.path.join(out, "keep"))  # a folder where the PNG should go: the rename fails
        p = self.plot(src, out)
        self.assertEqual(p.returncode, 2, "exit 2 when the output cannot be written (stderr: %s)" % p.stderr)
        self.assertIn(out, p.stderr)
        self.assertTrue(os.path.isdir(os.path.join(out, "keep")), "the folder is as it was")
        self.no_temporaries(self.dir)

    def test_render_failure_keeps_output(self):
        """write_png in-process with a figure whose savefig writes part of a file and then fails, as a full
        disk or an interrupted run would: out keeps its old bytes and no temporary is left."""
        pc = load_module()
        out = os.path.join(self.dir, "kept.png")
        with open(out, "wb") as f:
            f.write(b"the previous plot")

        class Failing:
            def savefig(self, f, **kw):
                f.write(b"\x89PNG half a plot")
                raise RuntimeError("render failed")
        with self.assertRaises(RuntimeError):
            pc.write_png(Failing(), out)
        self.assertEqual(read_bytes(out), b"the previous plot", "a failed write leaves the old output")
        self.no_temporaries(self.dir)

    def test_names_are_text(self):
        doc = synthetic()
        # Names and text from the file are plain text: as TeX these would not parse ("Unknown symbol").
        doc["layout"] = "osv_$\\thrustlut$"
        doc["groups"] = {"bow $\\nogroup$": doc["groups"]["bow"], "stern_$\\x$": doc["groups"]["stern-port"]}
        doc["wcsf_group"] = ["bow $\\nogroup$" if g == "bow" else "stern_$\\x$" for g in doc["wcsf_group"]]
        doc["summary"]["text"] = "WCSF $\\worst$ at 10 deg"
        doc["environment"] = "$\\env$.yaml"
        self.assert_plausible_png(self.plot_ok(self.write_json(doc), os.path.join(self.dir, "t.png"), "--groups"))

    # ------------------------------------------------------------------ pixels
    def intact_pixels(self, degs):
        """For each heading in degs: row and column of the pixels that are the intact colour in the plot of
        spike(heading) and in none of the others (the same axes limits, labels and legend: only the spike
        moves)."""
        images = []
        for d in degs:
            png = self.plot_ok(self.write_json(spike(d), "spike%d.json" % d), os.path.join(self.dir, "spike%d.png" % d))
            images.append(matplotlib.image.imread(png)[..., :3])
            self.assertEqual(images[-1].shape, images[0].shape, "all spike plots have the same size")
        blue = [np.all(np.abs(im - INTACT_RGB) < 0.12, axis=-1) for im in images]
        out = {}
        for i, d in enumerate(degs):
            only = blue[i].copy()
            for j in range(len(degs)):
                if j != i:
                    only &= ~blue[j]
            rows, cols = np.nonzero(only)
            self.assertGreater(rows.size, 50, "the spike at %d deg has its own intact-coloured pixels" % d)
            out[d] = (rows, cols)
        return out

    def test_orientation_clockwise_from_bow(self):
        px = self.intact_pixels((0, 90, 180, 270))
        (r0, c0), (r90, c90), (r180, c180), (r270, c270) = (px[d] for d in (0, 90, 180, 270))
        self.assertGreater(c90.mean() - c270.mean(), 100, "weather from 90 deg (starboard) is drawn right of 270 deg")
        self.assertLess(r0.mean() - r180.mean(), -100, "weather from the bow (0 deg) is drawn above 180 deg")
        self.assertLess(np.ptp(r90), np.ptp(c90), "the 90-deg spike is horizontal")
        self.assertLess(np.ptp(c0), np.ptp(r0), "the 0-deg spike is vertical")
        centre_c, centre_r = (c90.mean() + c270.mean()) / 2, (r0.mean() + r180.mean()) / 2
        self.assertLess(abs(c0.mean() - centre_c), 15, "the 0-deg spike points straight up from the centre")
        self.assertLess(abs(r90.mean() - centre_r), 15, "the 90-deg spike points straight right from the centre")

    def test_flat_differs_from_spike(self):
        flat = spike(90, 0.0)
        flat["intact"] = [20.0] * len(HEADINGS)
        one = spike(90, 20.0)
        a = self.plot_ok(self.write_json(flat, "flat.json"), os.path.join(self.dir, "flat.png"))
        b = self.plot_ok(self.write_json(one, "one.json"), os.path.join(self.dir, "one.png"))
        ia, ib = matplotlib.image.imread(a), matplotlib.image.imread(b)
        self.assertEqual(ia.shape, ib.shape)
        changed = np.any(np.abs(ia - ib) > 0.1, axis=-1)
        self.assertGreater(int(changed.sum()), 500, "a circle and a single spike differ in many pixels")

    # ------------------------------------------------------------------ labels
    # ------------------------------------------------------------------ utilisation (issue 32)
    def with_utilisation(self):
        """synthetic() with a utilisation key: four units, one failed in each group, null at one heading."""
        doc = synthetic()
        units = ["bow-tunnel-1", "bow-tunnel-2", "stern-stbd", "stern-port"]
        failed = {"intact": [], "bow": ["bow-tunnel-1", "bow-tunnel-2"], "stern-port": ["stern-port"]}
        doc["utilisation"] = {
            c: [{u: round(0.5 + 0.5 * math.cos(math.radians(h + 40 * k)) ** 2, 4) for k, u in enumerate(units)
                 if u not in f} for h in HEADINGS] for c, f in failed.items()}
        doc["utilisation"]["bow"][9] = {u: None for u in ("stern-stbd", "stern-port")}  # not even calm held
        return doc

    def test_utilisation_figure(self):
        src = self.write_json(self.with_utilisation())
        polar = os.path.join(self.dir, "polar.png")
        a = os.path.join(self.dir, "a.png")
        b = os.path.join(self.dir, "b.png")
        self.plot_ok(src, polar, "--utilisation", a)
        self.plot_ok(src, os.path.join(self.dir, "polar2.png"), "--utilisation", b)
        self.assert_plausible_png(a)
        self.assert_plausible_png(polar)
        self.assertEqual(read_bytes(a), read_bytes(b), "two runs give the same bytes")
        self.assertNotEqual(read_bytes(a), read_bytes(polar), "the utilisation figure is not the polar")
        self.no_temporaries(self.dir)

    def test_bad_utilisation_exits_2_and_writes_nothing(self):
        cases = []
        doc = self.with_utilisation()
        del doc["utilisation"]["stern-port"]
        cases.append((doc, "utilisation.stern-port"))
        doc = self.with_utilisation()
        doc["utilisation"]["intact"][3]["stern-stbd"] = -0.1
        cases.append((doc, "utilisation.intact[3].stern-stbd"))
        doc = self.with_utilisation()
        doc["utilisation"]["bow"] = doc["utilisation"]["bow"][:5]
        cases.append((doc, "utilisation.bow"))
        doc = synthetic()
        cases.append((doc, "utilisation"))
        pc = load_module()
        for k, (doc, key) in enumerate(cases):  # in-process: matplotlib is imported once
            src = self.write_json(doc, "bad%d.json" % k)
            with self.assertRaises(pc.InputError, msg=key) as e:
                pc.utilisation(src, pc.load(src))
            self.assertIn("'%s'" % key, str(e.exception))
        out = os.path.join(self.dir, "bad.png")  # and one through the command: exit 2, no figure at all
        p = self.plot(src, out + ".polar.png", "--utilisation", out)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("'utilisation'", p.stderr)
        self.assertFalse(os.path.exists(out) or os.path.exists(out + ".polar.png"), "nothing written")

    def test_without_matplotlib_exits_3(self):
        # -S leaves out site-packages, where Debian's matplotlib and numpy are.
        src = self.write_json(synthetic())
        out = os.path.join(self.dir, "none.png")
        p = subprocess.run([sys.executable, "-S", SCRIPT, src, "-o", out], capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertIn("needs python3-matplotlib and python3-numpy", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_capped_label(self):
        pc = load_module()
        doc = pc.load(self.write_json(synthetic()))
        label = pc.curve_label("intact", doc["intact"], doc["cap"])
        self.assertIn("capped at 50 m/s", label)
        self.assertIn("\u2265 50 m/s", label)
        self.assertEqual(pc.curve_label("worst case", doc["wcsf"], doc["cap"]), "worst case",
                         "a curve below the cap has a plain label")
        self.assertEqual([name for name, _ in doc["groups"]], ["bow", "stern-port"], "groups keep the file's order")


def main():
    global SCRIPT, WORK
    ap = argparse.ArgumentParser(description="test of capability/plot_capability.py", add_help=False)
    ap.add_argument("--script", required=True, help="capability/plot_capability.py")
    ap.add_argument("--out", help="work folder (kept; default: a temporary folder, removed)")
    a, rest = ap.parse_known_args()
    SCRIPT = os.path.abspath(a.script)
    if not os.path.isfile(SCRIPT):
        print("FAIL: %s: no such file" % SCRIPT)
        return 1
    if a.out:
        WORK = os.path.join(os.path.abspath(a.out), "plot_capability")
        shutil.rmtree(WORK, ignore_errors=True)
        os.makedirs(WORK)
    else:
        WORK = tempfile.mkdtemp(prefix="plot_capability_test.")
    try:
        prog = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2)
    finally:
        if not a.out:
            shutil.rmtree(WORK, ignore_errors=True)
    return 0 if prog.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
