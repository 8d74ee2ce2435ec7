#!/usr/bin/env python3
"""The DP capability plot of a `thrustlut capability` result: limiting wind speed against heading.

usage: /usr/bin/python3 capability/plot_capability.py CAPABILITY_JSON -o OUT.png [--groups]
                                                      [--utilisation UTILISATION.png]

`thrustlut capability` runs it itself (capability.png, capability_utilisation.png in its --out;
docs/capability.md#outputs); run it by hand to draw a figure again.

CAPABILITY_JSON is the capability.json written by `thrustlut capability`; its keys read here:
  layout          the layout's name (in the title)
  headings_deg    the headings [deg], the direction the weather comes FROM, clockwise from the bow;
                  strictly increasing in [0, 360)
  intact, wcsf    the limiting wind speed [m/s] at each heading, all thrusters / the worst case single
                  failure (per heading the least over the groups); one finite value >= 0 per heading
  groups          a map group -> its list (the speeds with that redundancy group failed), in order
  wcsf_group      (optional) the group that limits at each heading; each one of groups' names
  max_speed_m_s   the search's cap: a value equal to it means "at least that"; no value exceeds it
  summary.text    the summary line (under the title)
  environment, dynamic_allowance, thrust_reserve   (optional) shown under the plot
  utilisation     (with --utilisation) a map configuration -> per heading a map thruster -> its
                  thrust over its rating at the limiting load (a number >= 0, or null where not
                  even calm is held); "intact" and each group
A value 0 means the vessel cannot hold at that heading even in calm wind (e.g. current alone).
It writes OUT.png: a polar plot with the bow (0 deg) at the top and headings increasing clockwise,
radius the limiting wind speed from 0 m/s; the intact curve solid, the WCSF curve dashed, each closed
at 360 deg; with --groups also each group's curve, thin, labelled "without GROUP"; the bow sector
+-30 deg shaded; a curve that reaches max_speed_m_s says so in its legend label ("capped at ...").
OUT.png is written to a temporary file in its folder and then renamed over OUT.png, so a failed run
leaves an existing OUT.png as it was. The output is deterministic (no dates or versions in the PNG).
With --utilisation it also writes UTILISATION.png (the same way): one panel per configuration, each
thruster's utilisation against heading, the thrust limit (1) dashed.
Bad input exits 2 with a message naming the file, the key and the rule.
Needs Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3); without them it
exits 3 with a message saying so (`thrustlut capability` then writes no figure and succeeds).
"""
import argparse
import json
import math
import os
import sys
import tempfile
import textwrap

MISSING_MODULES = 3  # exit code without matplotlib or numpy: `thrustlut capability` then skips the figures
try:
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "thrustlut"  # fixed ids should the figure ever be saved as SVG
    import matplotlib.pyplot as plt  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as _missing:
    if __name__ != "__main__":
        raise
    sys.stderr.write("plot_capability.py: %s: needs python3-matplotlib and python3-numpy (Debian's, run with "
                     "/usr/bin/python3)\n" % _missing)
    sys.exit(MISSING_MODULES)

PNG_METADATA = {"Software": None}  # no version or date in the PNG: the same input gives the same bytes
BOW_SECTOR_DEG = 30.0
CAP_RTOL = 1e-9  # a value within this (relative) of max_speed_m_s counts as capped
PROG = "plot_capability.py"
GROUP_COLOURS = ["C%d" % k for k in (2, 1, 4, 5, 6, 7, 8, 9)]  # not C0 (intact) or C3 (WCSF)


class InputError(Exception):
    """Bad input; the message says which file, which key and what rule."""


# ---------------------------------------------------------------------------- input
def _is_number(v):
    return not isinstance(v, bool) and isinstance(v, (int, float))


def _speeds(path, key, v, n, cap):
    """The list v of key as floats: one finite value in [0, cap] per heading (n)."""
    if not isinstance(v, list):
        raise InputError("%s: key '%s': must be a list of speeds [m/s]" % (path, key))
    if len(v) != n:
        raise InputError("%s: key '%s': %d values, but headings_deg has %d (one value per heading)" % (
            path, key, len(v), n))
    for i, x in enumerate(v):
        if not _is_number(x) or not math.isfinite(x):
            raise InputError("%s: key '%s[%d]' = %r: must be a finite number" % (path, key, i, x))
        if x < 0:
            raise InputError("%s: key '%s[%d]' = %r: must be >= 0 (a speed)" % (path, key, i, x))
        if x > cap * (1 + CAP_RTOL):
            raise InputError("%s: key '%s[%d]' = %r: must not exceed max_speed_m_s = %r" % (path, key, i, x, cap))
    return np.array(v, dtype=float)


def load(path):
    """The capability file as {layout, headings, intact, wcsf, groups (ordered), cap, text, notes}."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise InputError("%s: cannot read: %s" % (path, e.strerror))
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError("%s: not JSON: %s" % (path, e))
    if not isinstance(doc, dict):
        raise InputError("%s: must be a JSON object (a `thrustlut capability` capability.json)" % path)
    for key in ("layout", "headings_deg", "max_speed_m_s", "intact", "groups", "wcsf", "summary"):
        if key not in doc:
            raise InputError("%s: key '%s': missing" % (path, key))
    if not isinstance(doc["layout"], str) or not doc["layout"]:
        raise InputError("%s: key 'layout' = %r: must be a non-empty string" % (path, doc["layout"]))
    cap = doc["max_speed_m_s"]
    if not _is_number(cap) or not math.isfinite(cap) or cap <= 0:
        raise InputError("%s: key 'max_speed_m_s' = %r: must be a finite number > 0" % (path, cap))
    cap = float(cap)

    headings = doc["headings_deg"]
    if not isinstance(headings, list) or not headings:
        raise InputError("%s: key 'headings_deg': must be a non-empty list of headings [deg]" % path)
    for i, h in enumerate(headings):
        if not _is_number(h) or not math.isfinite(h):
            raise InputError("%s: key 'headings_deg[%d]' = %r: must be a finite number" % (path, i, h))
        if not 0 <= h < 360:
            raise InputError("%s: key 'headings_deg[%d]' = %r: must be in [0, 360)" % (path, i, h))
        if i and h <= headings[i - 1]:
            raise InputError("%s: key 'headings_deg[%d]' = %r: must be greater than headings_deg[%d] = %r "
                             "(strictly increasing)" % (path, i, h, i - 1, headings[i - 1]))
    n = len(headings)

    intact = _speeds(path, "intact", doc["intact"], n, cap)
    wcsf = _speeds(path, "wcsf", doc["wcsf"], n, cap)
    if not isinstance(doc["groups"], dict):
        raise InputError("%s: key 'groups': must be a map of group name -> list of speeds" % path)
    groups = [(name, _speeds(path, "groups.%s" % name, v, n, cap)) for name, v in doc["groups"].items()]
    if "wcsf_group" in doc:
        wg = doc["wcsf_group"]
        if not isinstance(wg, list) or len(wg) != n:
            raise InputError("%s: key 'wcsf_group': must be a list with one group name per heading (%d)" % (path, n))
        for i, g in enumerate(wg):
            if not isinstance(g, str) or g not in doc["groups"]:
                raise InputError("%s: key 'wcsf_group[%d]' = %r: must name one of the groups (%s)" % (
                    path, i, g, ", ".join(doc["groups"]) or "none"))

    summary = doc["summary"]
    if not isinstance(summary, dict) or "text" not in summary:
        raise InputError("%s: key 'summary.text': missing" % path)
    if not isinstance(summary["text"], str):
        raise InputError("%s: key 'summary.text' = %r: must be a string" % (path, summary["text"]))

    notes = []
    for key in ("environment", "dynamic_allowance", "thrust_reserve"):  # shown as given, when given
        v = doc.get(key)
        if isinstance(v, str) and v:
            notes.append("%s %s" % (key.replace("_", " "), v))
        elif _is_number(v) and math.isfinite(v):
            notes.append("%s %g" % (key.replace("_", " "), v))
    return {"layout": doc["layout"], "headings": np.array(headings, dtype=float), "intact": intact,
            "wcsf": wcsf, "groups": groups, "cap": cap, "text": summary["text"], "notes": notes,
            "utilisation": doc.get("utilisation")}


def utilisation(path, c):
    """The utilisation key as [(configuration, [(thruster, values per heading, nan for null)])]: "intact"
    and each group, in the file's order."""
    u = c["utilisation"]
    if not isinstance(u, dict):
        raise InputError("%s: key 'utilisation': missing, or not a map of configuration -> list per heading" % path)
    n = len(c["headings"])
    out = []
    for name in ["intact"] + [g for g, _ in c["groups"]]:
        rows = u.get(name)
        key = "utilisation.%s" % name
        if not isinstance(rows, list) or len(rows) != n:
            raise InputError("%s: key '%s': must be a list with one map per heading (%d)" % (path, key, n))
        names = []
        for i, row in enumerate(rows):
            if not isinstance(row, dict):
                raise InputError("%s: key '%s[%d]': must be a map thruster -> utilisation" % (path, key, i))
            for t in row:
                if t not in names:
                    names.append(t)
        series = []
        for t in names:
            v = []
            for i, row in enumerate(rows):
                x = row.get(t)
                if x is not None and (not _is_number(x) or not math.isfinite(x) or x < 0):
                    raise InputError("%s: key '%s[%d].%s' = %r: must be a finite number >= 0 or null" % (
                        path, key, i, t, x))
                v.append(math.nan if x is None else float(x))
            series.append((t, np.array(v)))
        out.append((name, series))
    return out


def utilisation_figure(cap_doc, configurations):
    """Each configuration's panel: every thruster's utilisation against heading (not saved)."""
    c = cap_doc
    cols = 2
    rows = (len(configurations) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(11.0, 1.2 + 2.5 * rows), squeeze=False, sharex=True, sharey=True)
    colours = {}
    for name, series in configurations:
        for t, _ in series:
            colours.setdefault(t, "C%d" % (len(colours) % 10))
    top = max([1.0] + [float(np.nanmax(v)) for _, s in configurations for _, v in s if np.any(np.isfinite(v))])
    for k, (name, series) in enumerate(configurations):
        ax = axes[k // cols][k % cols]
        ax.axvspan(0, BOW_SECTOR_DEG, color="0.55", alpha=0.15, lw=0)
        ax.axvspan(360 - BOW_SECTOR_DEG, 360, color="0.55", alpha=0.15, lw=0)
        ax.axhline(1.0, color="0.3", lw=0.8, ls="--")
        for t, v in series:
            h, y = np.append(c["headings"], c["headings"][0] + 360.0), np.append(v, v[0])
            ax.plot(h, y, color=colours[t], lw=1.4, marker=".", ms=3, label=t)
        ax.set_title("intact" if name == "intact" else "without %s" % name, fontsize=9, loc="left")
        ax.set_xlim(0, 360)
        ax.set_ylim(0, top * 1.08)
        ax.set_xticks(np.arange(0, 361, 45))
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    for k in range(len(configurations), rows * cols):
        axes[k // cols][k % cols].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("direction the weather comes from [deg, clockwise from the bow]", fontsize=8)
    for row in axes:
        row[0].set_ylabel("thrust / rating", fontsize=8)
    handles = [plt.Line2D([], [], color=col, lw=1.4, label=t) for t, col in colours.items()]
    legend = fig.legend(handles=handles, loc="upper right", fontsize=8, frameon=False, ncol=min(4, len(handles)))
    for t in legend.get_texts():
        t.set_parse_math(False)
    fig.suptitle("Thruster utilisation at the limiting load: %s" % c["layout"], fontsize=12, x=0.02, ha="left",
                 parse_math=False)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return fig


# ---------------------------------------------------------------------------- figure
def capped(values, cap):
    """How many values reach the search's cap (they mean "at least cap")."""
    return int(np.count_nonzero(values >= cap * (1 - CAP_RTOL)))


def curve_label(name, values, cap):
    """The legend label of a curve; says when the curve reaches the cap (its value there is a lower bound)."""
    k = capped(values, cap)
    if not k:
        return name
    return "%s (capped at %g m/s: \u2265 %g m/s at %d heading%s)" % (name, cap, cap, k, "" if k == 1 else "s")


def closed(headings, values):
    """Theta [rad] and r of a curve closed at 360 deg (the first point repeated)."""
    theta = np.radians(np.append(headings, headings[0] + 360.0))
    return theta, np.append(values, values[0])


def figure(cap_doc, with_groups):
    """The capability figure (not saved)."""
    c = cap_doc
    fig = plt.figure(figsize=(10.5, 7.8))
    ax = fig.add_axes([0.05, 0.08, 0.56, 0.74], projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    curves = [c["intact"], c["wcsf"]] + ([v for _, v in c["groups"]] if with_groups else [])
    top = max(float(np.max(v)) for v in curves)
    top = 1.0 if top <= 0 else top * 1.08

    handles = []
    sector = np.radians(np.linspace(-BOW_SECTOR_DEG, BOW_SECTOR_DEG, 61))
    bow = ax.fill_between(sector, 0, top, color="0.55", alpha=0.15, lw=0, zorder=0,
                          label="bow sector \u00b1%g\u00b0" % BOW_SECTOR_DEG)
    if with_groups:
        for i, (name, v) in enumerate(c["groups"]):
            handles += ax.plot(*closed(c["headings"], v), color=GROUP_COLOURS[i % len(GROUP_COLOURS)], lw=0.9,
                               alpha=0.85, zorder=2, label=curve_label("without %s" % name, v, c["cap"]))
    intact = ax.plot(*closed(c["headings"], c["intact"]), color="C0", lw=2.0, ls="-", zorder=4,
                     label=curve_label("intact", c["intact"], c["cap"]))
    wcsf = ax.plot(*closed(c["headings"], c["wcsf"]), color="C3", lw=2.0, ls="--", zorder=3,
                   label=curve_label("worst case single failure (WCSF)", c["wcsf"], c["cap"]))
    handles = intact + wcsf + handles + [bow]

    ax.set_ylim(0, top)
    ax.set_thetagrids(np.arange(0, 360, 30), labels=["%d\u00b0" % d for d in range(0, 360, 30)])
    ax.set_rlabel_position(105)
    ax.tick_params(axis="y", labelsize=8)
    ax.grid(alpha=0.4)
    ax.set_xlabel("radius: limiting wind speed [m/s]; angle: direction the weather comes from, "
                  "clockwise from the bow (0\u00b0)", fontsize=8, labelpad=14)
    legend = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.12, 1.0), fontsize=8, frameon=False,
                       borderaxespad=0)
    for t in legend.get_texts():
        t.set_parse_math(False)  # names from the file are text: a "$" or "_" in them is no TeX

    fig.suptitle("DP capability: %s" % c["layout"], fontsize=13, y=0.975, parse_math=False)
    lines = []
    for para in c["text"].splitlines() or [""]:
        lines += textwrap.wrap(para, 120) or [""]
    fig.text(0.5, 0.925, "\n".join(lines), ha="center", va="top", fontsize=8.5, parse_math=False)
    if c["notes"]:
        fig.text(0.99, 0.01, ", ".join(c["notes"]), ha="right", va="bottom", fontsize=7, color="0.35",
                 parse_math=False)
    return fig


def write_png(fig, out):
    """Saves fig as PNG to a temporary file next to out, then renames it to out (atomic on POSIX)."""
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(out) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=110, metadata=PNG_METADATA, bbox_inches="tight", pad_inches=0.15)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would otherwise become out's mode
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return out


# ---------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("capability", metavar="CAPABILITY_JSON", help="a `thrustlut capability` capability.json")
    ap.add_argument("-o", "--out", required=True, metavar="OUT.png", help="the PNG to write")
    ap.add_argument("--groups", action="store_true", help="also draw each redundancy group failure's curve")
    ap.add_argument("--utilisation", metavar="UTILISATION.png",
                    help="also draw each thruster's utilisation at the limiting load, per configuration")
    a = ap.parse_args(argv)
    try:
        c = load(a.capability)
        configurations = utilisation(a.capability, c) if a.utilisation else None
    except InputError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 2
    figures = [(figure(c, a.groups), a.out)]
    if configurations is not None:
        figures.append((utilisation_figure(c, configurations), a.utilisation))
    try:
        for fig, out in figures:
            write_png(fig, out)
            print(out)
    except OSError as e:
        sys.stderr.write("%s: %s: cannot write: %s\n" % (PROG, out, e.strerror or e))
        return 2
    finally:
        for fig, _ in figures:
            plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
