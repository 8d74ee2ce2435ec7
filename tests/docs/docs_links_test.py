#!/usr/bin/python3
"""Every document the repository cites is in the repository (issue 11, section 5).

usage: docs_links_test.py SOURCE_DIR

Over every tracked file (`git ls-files`; without git, the tree minus .git and build folders):
  - no citation of the maintainers' planning pages outside the repository: the sibling "shared"
    folder, its SPEC and ARCHITECTURE pages, or SPEC sections (the patterns are in FORBIDDEN);
  - every docs/<name>.md mentioned anywhere (code comments included) exists, and so does its
    #anchor when one is given;
and in every Markdown file, every relative link [text](target) resolves to a file or folder, and
its #anchor (or a bare #anchor in the same file) to a heading of the target.
Anchors are GitHub's: the heading text lower-cased, punctuation dropped, spaces made hyphens.
Prints each problem as FILE:LINE: message and exits 1 if there is any.
"""
import os
import re
import subprocess
import sys

# Built from pieces so that this file does not match itself.
FORBIDDEN = [
    ("../" + "shared", "cites the sibling folder ../" + "shared, which a user does not have"),
    ("SPEC" + ".md", "cites SPEC" + ".md, which is not in the repository"),
    ("SPEC" + " \u00a7", "cites a SPEC" + " section, which is not in the repository"),
    ("ARCHITECTURE" + ".md", "cites ARCHITECTURE" + ".md, which is not in the repository"),
]
DOC_REF = re.compile(r"(?<![\w./-])((?:\.\./)*docs/[\w.-]+?\.md)(#[\w-]+)?")
MD_LINK = re.compile(r"\[[^\]\n]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^ {0,3}(```|~~~)")
HEADING = re.compile(r"^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
HTML_ANCHOR = re.compile(r"<a\s+(?:id|name)=\"([^\"]+)\"")
SKIP_DIRS = {".git", "runs"}


# Fuzz corpora are machine-mutated inputs (tests/fuzz/), not documents: their text is not checked.
SKIP_PREFIXES = ("tests/fuzz/corpus/",)


def tracked_files(src):
    return [f for f in all_files(src) if not f.startswith(SKIP_PREFIXES)]


def all_files(src):
    try:
        out = subprocess.run(["git", "-C", src, "ls-files", "-z"], capture_output=True, check=True).stdout
        files = [f for f in out.decode("utf-8", "replace").split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for root, dirs, names in os.walk(src):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.startswith("build")
                   and not os.path.exists(os.path.join(root, d, "CMakeCache.txt"))]
        for n in names:
            files.append(os.path.relpath(os.path.join(root, n), src))
    return files


def read_text(path):
    with open(path, "rb") as f:
        data = f.read()
    if b"\0" in data[:8192]:
        return None  # binary (figures)
    return data.decode("utf-8", "replace")


def without_fences(text):
    """The lines of a Markdown text with fenced code blocks blanked (line numbers kept)."""
    lines, inside = [], False
    for line in text.split("\n"):
        if FENCE.match(line):
            inside = not inside
            lines.append("")
        else:
            lines.append("" if inside else line)
    return lines


def slug(heading):
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text only
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


_anchor_cache = {}


def anchors(path):
    if path not in _anchor_cache:
        found, seen = set(), {}
        for line in without_fences(read_text(path) or ""):
            found.update(HTML_ANCHOR.findall(line))
            m = HEADING.match(line)
            if m:
                s = slug(m.group(2))
                n = seen.get(s, 0)
                seen[s] = n + 1
                found.add(s if n == 0 else "%s-%d" % (s, n))
        _anchor_cache[path] = found
    return _anchor_cache[path]


def main(src):
    src = os.path.abspath(src)
    problems = []
    files = tracked_files(src)
    doc_refs = links = 0
    for rel in files:
        path = os.path.join(src, rel)
        if not os.path.isfile(path):
            continue
        text = read_text(path)
        if text is None:
            continue
        lines = text.split("\n")
        for number, line in enumerate(lines, 1):
            for pattern, message in FORBIDDEN:
                if pattern in line:
                    problems.append("%s:%d: %s" % (rel, number, message))
            for m in DOC_REF.finditer(line):
                doc_refs += 1
                target = m.group(1)
                while target.startswith("../"):
                    target = target[3:]
                if not os.path.isfile(os.path.join(src, target)):
                    problems.append("%s:%d: %s does not exist" % (rel, number, m.group(1)))
                elif m.group(2) and target.endswith(".md") and m.group(2)[1:] not in anchors(os.path.join(src, target)):
                    problems.append("%s:%d: %s has no heading for %s" % (rel, number, target, m.group(2)))
        if not rel.endswith(".md"):
            continue
        for number, line in enumerate(without_fences(text), 1):
            for m in MD_LINK.finditer(re.sub(r"`[^`]*`", "", line)):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                    continue  # https:, mailto:
                links += 1
                file_part, _, anchor = target.partition("#")
                resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
                if not os.path.exists(resolved):
                    problems.append("%s:%d: link target %s does not exist" % (rel, number, target))
                elif anchor and resolved.endswith(".md") and anchor not in anchors(resolved):
                    problems.append("%s:%d: link %s: no heading for #%s" % (rel, number, target, anchor))
    for p in problems:
        print(p)
    print("%d files, %d docs/ references, %d Markdown links checked: %d problems"
          % (len(files), doc_refs, links, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
