#!/usr/bin/env python3
"""The architecture test: the layers and libraries of docs/contributing.md, enforced.

Reads the table of allowed edges between the markers `architecture-table: begin/end` in
docs/contributing.md, the configured build tree's targets from CMake's file API (codemodel v2: each
target's folder, sources and direct dependencies; no build needed), and every source file of each
folder. Fails (exit 1, one line per violation) when
  - a target links a project target of a folder its row does not allow (or a project target lives
    in a folder the table does not name);
  - a file includes a project header owned by a folder its row does not allow;
  - a runtime file includes anything but the C / C++ standard libraries and the runtime's own headers;
  - a source file of one folder is compiled into a target of another;
  - a product source file (in a layer's folder) is longer than 800 lines.
Tests (tests/) and benchmarks (bench/) sit above every layer: their targets may use everything,
but a layer's source file may not be compiled into them either.

--self-test injects one violation of each kind into the real tree's data and fails unless every
one is reported (and the unmodified data passes), so the test itself can fail.
"""
import argparse
import copy
import json
import os
import re
import sys

TABLE_BEGIN = "<!-- architecture-table: begin -->"
TABLE_END = "<!-- architecture-table: end -->"
# Folders above every layer: their targets may depend on anything.
EXEMPT_FOLDERS = ("tests", "bench", "examples")
# Build-settings-only interface targets defined at the top level (warnings), usable by all.
SETTINGS_TARGETS = {"thrustlut_warnings"}
SOURCE_EXTENSIONS = (".cpp", ".hpp", ".h", ".c", ".cc", ".hh")
# A library small enough to read: no product source file (in a layer's folder) over this many lines.
MAX_FILE_LINES = 800

# The C++17 standard library headers and the C standard headers (C99/C11 names and <cname> forms).
STD_HEADERS = set("""
algorithm any array atomic bitset cassert cctype cerrno cfenv cfloat charconv chrono cinttypes
climits clocale cmath codecvt complex condition_variable csetjmp csignal cstdarg cstddef cstdint
cstdio cstdlib cstring ctime cuchar cwchar cwctype deque exception execution filesystem forward_list
fstream functional future initializer_list iomanip ios iosfwd iostream istream iterator limits list
locale map memory memory_resource mutex new numeric optional ostream queue random ratio regex
scoped_allocator set shared_mutex sstream stack stdexcept streambuf string string_view
system_error thread tuple type_traits typeindex typeinfo unordered_map unordered_set utility
valarray variant vector
assert.h complex.h ctype.h errno.h fenv.h float.h inttypes.h iso646.h limits.h locale.h math.h
setjmp.h signal.h stdalign.h stdarg.h stdatomic.h stdbool.h stddef.h stdint.h stdio.h stdlib.h
stdnoreturn.h string.h tgmath.h threads.h time.h uchar.h wchar.h wctype.h
""".split())

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def fail_list():
    return []


def parse_table(contributing_path):
    text = open(contributing_path, encoding="utf-8").read()
    if TABLE_BEGIN not in text or TABLE_END not in text:
        sys.exit(f"{contributing_path}: no table between '{TABLE_BEGIN}' and '{TABLE_END}'")
    body = text.split(TABLE_BEGIN, 1)[1].split(TABLE_END, 1)[0]
    rows = {}
    for line_no, line in enumerate(body.strip().splitlines(), 1):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] in ("folder",) or set(cells[0]) <= set("-: "):
            continue
        folder = cells[0].strip("`")
        names = re.findall(r"`([^`]+)`", cells[1])
        wildcard = "thrustlut_add_table" in names
        targets = {n for n in names if n != "thrustlut_add_table"}
        allowed = {u.strip("`") for u in re.findall(r"`([^`]+)`", cells[2])}
        rows[folder] = {"targets": targets, "wildcard": wildcard, "allowed": allowed}
    if not rows:
        sys.exit(f"{contributing_path}: the architecture table has no rows")
    for folder, row in rows.items():
        for a in row["allowed"]:
            if a not in rows:
                sys.exit(f"{contributing_path}: row '{folder}' allows '{a}', which is not a folder of the table")
    return rows


def folder_of(path, rows):
    """The table folder holding a source-relative path (longest prefix), 'exempt:<top>' for tests,
    bench and examples, or None."""
    path = path.replace(os.sep, "/")
    best = None
    for folder in rows:
        if path == folder or path.startswith(folder + "/"):
            if best is None or len(folder) > len(best):
                best = folder
    if best is None:
        top = path.split("/", 1)[0]
        if top in EXEMPT_FOLDERS:
            return "exempt:" + top
    return best


def load_codemodel(build_dir, source_dir):
    reply = os.path.join(build_dir, ".cmake", "api", "v1", "reply")
    if not os.path.isdir(reply):
        # CMake reads file-API queries when it starts, so the query the top-level CMakeLists.txt
        # writes is answered from the second configure on: configure once more (no build).
        print(f"architecture: no file-API reply yet in {build_dir}; re-running cmake there")
        import subprocess
        subprocess.run(["cmake", build_dir], check=True, stdout=subprocess.DEVNULL)
    if not os.path.isdir(reply):
        sys.exit(f"{reply}: no CMake file-API reply; configure the build tree again "
                 "(the top-level CMakeLists.txt writes the codemodel query)")
    indexes = sorted(f for f in os.listdir(reply) if f.startswith("index-") and f.endswith(".json"))
    if not indexes:
        sys.exit(f"{reply}: no index file")
    index = json.load(open(os.path.join(reply, indexes[-1])))
    codemodel_ref = None
    for obj in index.get("objects", []):
        if obj.get("kind") == "codemodel":
            codemodel_ref = obj["jsonFile"]
    if codemodel_ref is None:
        sys.exit(f"{reply}: the index has no codemodel")
    codemodel = json.load(open(os.path.join(reply, codemodel_ref)))
    config = codemodel["configurations"][0]
    dirs = config["directories"]
    targets = {}
    for t in config["targets"]:
        data = json.load(open(os.path.join(reply, t["jsonFile"])))
        dir_source = dirs[t["directoryIndex"]]["source"]
        folder = "" if dir_source == "." else dir_source
        sources = []
        for s in data.get("sources", []):
            if s.get("isGenerated"):
                continue
            p = s["path"]
            if os.path.isabs(p):
                rel = os.path.relpath(p, source_dir)
                if rel.startswith(".."):
                    continue
                p = rel
            sources.append(p.replace(os.sep, "/"))
        targets[data["id"]] = {
            "name": data["name"],
            "type": data["type"],
            "folder": folder,
            "sources": sources,
            "deps": [d["id"] for d in data.get("dependencies", [])],
        }
    return targets


def check_targets(targets, rows):
    errors = []
    by_id = targets
    folder_targets = {}
    for tid, t in by_id.items():
        if t["name"] in SETTINGS_TARGETS:
            continue
        if t["type"] == "UTILITY":
            continue  # custom commands (e.g. the table generation steps) are not libraries
        f = folder_of(t["folder"], rows) if t["folder"] else None
        if f is None:
            errors.append(f"target {t['name']} is defined in '{t['folder'] or '.'}', a folder the table "
                          "of docs/contributing.md does not name: add a row or move it")
            continue
        t["layer"] = f
        folder_targets.setdefault(f, set()).add(t["name"])
    for folder, row in rows.items():
        present = folder_targets.get(folder, set())
        for name in sorted(row["targets"] - present):
            errors.append(f"docs/contributing.md names target {name} in '{folder}', but no such target is defined there")
        if not row["wildcard"]:
            for name in sorted(present - row["targets"]):
                errors.append(f"target {name} is defined in '{folder}' but its row does not name it")
    for tid, t in by_id.items():
        layer = t.get("layer")
        if layer is None:
            continue
        for d in t["deps"]:
            dep = by_id.get(d)
            if dep is None or dep["name"] in SETTINGS_TARGETS or dep.get("layer") is None:
                continue
            if dep["type"] == "UTILITY":
                continue
            if layer.startswith("exempt:") or dep["layer"] == layer:
                continue
            if dep["layer"].startswith("exempt:"):
                errors.append(f"target {t['name']} ({layer}) depends on {dep['name']} ({dep['layer']}): "
                              "a layer never uses tests or benchmarks")
            elif dep["layer"] not in rows[layer]["allowed"]:
                errors.append(f"target {t['name']} ({layer}) links {dep['name']} ({dep['layer']}): "
                              f"'{layer}' may use only {sorted(rows[layer]['allowed']) or 'the standard library'}")
        for s in t["sources"]:
            sf = folder_of(s, rows)
            if sf is None or sf.startswith("exempt:"):
                continue
            if sf != layer:
                errors.append(f"{s} (folder '{sf}') is compiled into target {t['name']} of '{layer}': "
                              "a file belongs to the library of its folder")
    return errors


def header_owners(source_dir, rows):
    """Project header include-name -> owning folder, from each folder's include/ trees."""
    owners = {}
    for folder in rows:
        inc = os.path.join(source_dir, folder, "include")
        if not os.path.isdir(inc):
            continue
        for root, _, files in os.walk(inc):
            for f in files:
                rel = os.path.relpath(os.path.join(root, f), inc).replace(os.sep, "/")
                owners[rel] = folder
    # Configured into the build tree and exposed by the model's include directories.
    owners.setdefault("thrustlut/version.hpp", "gen/model")
    return owners


def scan_files(source_dir, rows):
    files = {}
    lines = {}
    for folder in rows:
        base = os.path.join(source_dir, folder)
        for root, dirs, names in os.walk(base):
            dirs[:] = [d for d in dirs if not d.startswith(".")]
            for n in names:
                if n.endswith(SOURCE_EXTENSIONS):
                    p = os.path.join(root, n)
                    rel = os.path.relpath(p, source_dir).replace(os.sep, "/")
                    if folder_of(rel, rows) != folder:
                        continue  # belongs to a nested folder of the table
                    text = open(p, encoding="utf-8", errors="replace").read()
                    files[rel] = [(m.group(1), m.group(2)) for m in INCLUDE_RE.finditer(text)]
                    lines[rel] = text.count("\n")
    return files, lines


def check_includes(files, rows, owners, source_dir, table_headers):
    errors = []
    for rel, includes in sorted(files.items()):
        layer = folder_of(rel, rows)
        here = os.path.dirname(rel)
        for kind, name in includes:
            owner = owners.get(name)
            local = os.path.normpath(os.path.join(here, name)).replace(os.sep, "/")
            if owner is None and kind == '"' and os.path.exists(os.path.join(source_dir, local)):
                owner = folder_of(local, rows)
            if owner is None and name in table_headers:
                owner = "tables"
            if layer == "runtime":
                if owner == "runtime":
                    continue
                if kind == "<" and name in STD_HEADERS:
                    continue
                errors.append(f"{rel}: #include {kind}{name}{'>' if kind == '<' else kind}: the runtime "
                              "includes only the C / C++ standard libraries and its own headers")
                continue
            if owner is None or owner == layer:
                continue  # a third-party or standard header, or the folder's own
            if owner.startswith("exempt:"):
                errors.append(f"{rel}: includes {name} of '{owner[7:]}': a layer never includes tests")
            elif owner not in rows[layer]["allowed"]:
                errors.append(f"{rel}: includes {name}, owned by '{owner}': '{layer}' may use only "
                              f"{sorted(rows[layer]['allowed']) or 'the standard library'}")
    return errors


def generated_table_headers(source_dir):
    """Header names of the committed layouts' generated tables (<layout stem>.hpp/.h, dashes as
    underscores): owned by the 'tables' layer."""
    names = set()
    layouts = os.path.join(source_dir, "tables", "layouts")
    if os.path.isdir(layouts):
        for f in os.listdir(layouts):
            if f.endswith(".yaml"):
                stem = f[:-5].replace("-", "_")
                names.update({stem + ".hpp", stem + ".h"})
    return names


def check_lengths(lines):
    return [f"{rel}: {n} lines; a product source file has at most {MAX_FILE_LINES}: split it by job"
            for rel, n in sorted(lines.items()) if n > MAX_FILE_LINES]


def run_checks(targets, files, rows, owners, source_dir, table_headers, lines=None):
    targets = copy.deepcopy(targets)
    return (check_targets(targets, rows) + check_includes(files, rows, owners, source_dir, table_headers)
            + check_lengths(lines or {}))


def self_test(targets, files, rows, owners, source_dir, table_headers, lines):
    base = run_checks(targets, files, rows, owners, source_dir, table_headers, lines)
    if base:
        print("self-test: the unmodified tree already fails:", *base, sep="\n  ")
        return 1
    by_name = {t["name"]: tid for tid, t in targets.items()}
    injections = []

    def edge(src, dst):
        t = copy.deepcopy(targets)
        t[by_name[src]]["deps"].append(by_name[dst])
        return t, files

    def include(path, kind, name):
        f = copy.deepcopy(files)
        f.setdefault(path, []).append((kind, name))
        return targets, f

    def source(target, path):
        t = copy.deepcopy(targets)
        t[by_name[target]]["sources"].append(path)
        return t, files

    injections.append(("model links solve (upward edge)", edge("thrustlut_model", "thrustlut_solve")))
    injections.append(("solve links table_io (sideways edge)", edge("thrustlut_solve", "thrustlut_table_io")))
    injections.append(("sim links the cli", edge("thrustlut_sim", "thrustlut_cli_common")))
    injections.append(("runtime includes Eigen", include("runtime/include/thrustlut/allocator.hpp", "<", "Eigen/Dense")))
    injections.append(("runtime includes a gen header",
                       include("runtime/include/thrustlut/table_view.hpp", '"', "thrustlut/layout.hpp")))
    injections.append(("model includes a solve header", include("gen/model/src/layout.cpp", '"', "thrustlut/qp.hpp")))
    injections.append(("a gen/solve file built into the model",
                       source("thrustlut_model", "gen/solve/src/qp.cpp")))
    injections.append(("a sim file built into gen/verify", source("thrustlut_verify", "sim/src/dp.cpp")))
    long_file = dict(lines)
    long_file["gen/model/src/layout.cpp"] = MAX_FILE_LINES + 1
    failed = 0
    for label, (t, f), n in [(label, tf, lines) for label, tf in injections] + [
            (f"a {MAX_FILE_LINES + 1}-line product file", (targets, files), long_file)]:
        found = run_checks(t, f, rows, owners, source_dir, table_headers, n)
        status = "caught" if found else "MISSED"
        print(f"self-test: {label}: {status}" + (f" ({found[0]})" if found else ""))
        failed += not found
    print(f"self-test: {len(injections) + 1 - failed} of {len(injections) + 1} injected violations caught")
    return 1 if failed else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    source_dir = os.path.abspath(args.source)
    rows = parse_table(os.path.join(source_dir, "docs", "contributing.md"))
    targets = load_codemodel(os.path.abspath(args.build), source_dir)
    owners = header_owners(source_dir, rows)
    files, lines = scan_files(source_dir, rows)
    table_headers = generated_table_headers(source_dir)
    if args.self_test:
        return self_test(targets, files, rows, owners, source_dir, table_headers, lines)
    errors = run_checks(targets, files, rows, owners, source_dir, table_headers, lines)
    for e in errors:
        print("architecture:", e)
    n_targets = sum(1 for t in targets.values() if t["type"] != "UTILITY")
    print(f"architecture: {len(rows)} folders, {n_targets} targets, {len(files)} files checked, "
          f"{len(errors)} violations")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
