#!/usr/bin/env python3
"""Checks semloc's layers against the table in docs/architecture.md.

The table (between the markers `<!-- layers -->` and `<!-- /layers -->`) names each
source folder, its libraries and the folders it may include from. This script fails
when
  - a source file includes a header of a folder its own folder may not include (an
    upward or sideways include), or
  - with --build DIR: a library links one of ours that its folder may not use, or a
    library of the table does not exist in the build.

Usage: scripts/check_layers.py [--root DIR] [--build DIR]
       scripts/check_layers.py --self-test   (plants an upward include in a scratch
                                              tree and checks that it is reported)
Exit status 0: the layers hold; 1: a violation (each printed as file:line: ...);
2: the table itself cannot be read.
"""
import argparse
import os
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
SOURCES = (".h", ".cc", ".hpp", ".cpp")


class TableError(Exception):
    pass


def read_table(root):
    """{folder: (libraries, allowed folders)} from docs/architecture.md."""
    path = os.path.join(root, "docs", "architecture.md")
    try:
        text = open(path, encoding="utf-8").read()
    except OSError as e:
        raise TableError(f"{path}: cannot read: {e.strerror}")
    m = re.search(r"<!-- layers -->(.*?)<!-- /layers -->", text, re.S)
    if not m:
        raise TableError(f"{path}: no '<!-- layers -->' ... '<!-- /layers -->' table")
    line0 = text[: m.start()].count("\n") + 1
    table = {}
    for k, row in enumerate(m.group(1).splitlines()):
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[0].startswith("`"):
            continue  # header, rule or prose
        folder = cells[0].strip("`").rstrip("/")
        libs = re.findall(r"`([^`]+)`", cells[1])
        allowed = [] if cells[2] in ("—", "-", "") else re.findall(r"`([^`]+)`", cells[2])
        allowed = [a.rstrip("/") for a in allowed]
        if not folder or allowed == [] and cells[2] not in ("—", "-", ""):
            raise TableError(f"{path}:{line0 + k}: expected | `folder/` | `library` | `folder/`, ... or — |")
        table[folder] = (libs, allowed)
    if not table:
        raise TableError(f"{path}:{line0}: the layers table has no rows")
    return table


def layer_of(path, table):
    """The table's folder that holds `path` (the longest matching prefix), or None."""
    best = None
    for folder in table:
        if path == folder or path.startswith(folder + "/"):
            if best is None or len(folder) > len(best):
                best = folder
    return best


def check_includes(root, table):
    problems = []
    for folder in sorted(table):
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, folder)):
            dirnames.sort()
            for name in sorted(filenames):
                if not name.endswith(SOURCES):
                    continue
                full = os.path.join(dirpath, name)
                rel = os.path.relpath(full, root).replace(os.sep, "/")
                own = layer_of(rel, table)
                if own != folder:
                    continue  # a file of a deeper layer: checked under its own row
                allowed = set(table[own][1])
                with open(full, encoding="utf-8", errors="replace") as f:
                    for n, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        target = layer_of(m.group(1), table)
                        if target is None or target == own or target in allowed:
                            continue
                        may = ", ".join(f"{a}/" for a in sorted(allowed)) or "nothing of ours"
                        problems.append(f"{rel}:{n}: includes \"{m.group(1)}\" of layer {target}/, "
                                        f"but {own}/ may include only {may} (docs/architecture.md)")
    return problems


def check_links(build, table):
    """Direct links between our libraries, as the build wrote them (semloc_links.txt)."""
    path = os.path.join(build, "semloc_links.txt")
    try:
        lines = open(path, encoding="utf-8").read().splitlines()
    except OSError as e:
        return [f"{path}: cannot read ({e.strerror}): configure the build first"]
    links = {}
    for line in lines:
        name, _, deps = line.partition(":")
        links[name.strip()] = [d for d in deps.strip().split(";") if d]
    folder_of_lib = {lib: folder for folder, (libs, _) in table.items() for lib in libs}
    problems = [f"{path}: library {lib} of the layers table is not in the build"
                for lib in sorted(folder_of_lib) if lib not in links]
    for a, deps in sorted(links.items()):
        if a not in folder_of_lib:
            problems.append(f"{path}: library {a} has no row in the layers table")
            continue
        for b in deps:
            if b not in folder_of_lib:
                continue  # not one of ours
            fa, fb = folder_of_lib[a], folder_of_lib[b]
            allowed = table[fa][1]
            if fa != fb and fb not in allowed:
                problems.append(f"{path}: {a} ({fa}/) links {b} ({fb}/), which {fa}/ may not use (docs/architecture.md)")
    return problems


def run(root, build):
    try:
        table = read_table(root)
    except TableError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    problems = check_includes(root, table)
    if build:
        problems += check_links(build, table)
    for p in problems:
        print(f"error: {p}", file=sys.stderr)
    if not problems:
        print(f"layers hold: {len(table)} folders"
              f"{', their includes and links' if build else ', their includes'} as docs/architecture.md says")
    return 1 if problems else 0


def self_test():
    """A clean two-layer tree passes; the same tree with an upward include fails."""
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "docs"))
        os.makedirs(os.path.join(root, "core"))
        os.makedirs(os.path.join(root, "sim"))
        with open(os.path.join(root, "docs", "architecture.md"), "w") as f:
            f.write("<!-- layers -->\n| folder | libraries | may include |\n|---|---|---|\n"
                    "| `core/` | `semloc_core` | — |\n| `sim/` | `semloc_sim` | `core/` |\n<!-- /layers -->\n")
        with open(os.path.join(root, "core", "a.h"), "w") as f:
            f.write('#pragma once\n#include <vector>\n')
        with open(os.path.join(root, "sim", "b.h"), "w") as f:
            f.write('#pragma once\n#include "core/a.h"\n')
        if run(root, None) != 0:
            print("self-test: the clean tree was reported", file=sys.stderr)
            return 1
        with open(os.path.join(root, "core", "a.h"), "a") as f:
            f.write('#include "sim/b.h"\n')  # the planted upward include
        problems = check_includes(root, read_table(root))
        expected = 'core/a.h:3: includes "sim/b.h" of layer sim/'
        if len(problems) != 1 or not problems[0].startswith(expected):
            print(f"self-test: expected one problem starting {expected!r}, got {problems}", file=sys.stderr)
            return 1
        print(f"self-test: the planted include is reported: {problems[0]}")
        return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    parser.add_argument("--build", help="a configured build directory: also check the libraries' links")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    return run(os.path.abspath(args.root), args.build)


if __name__ == "__main__":
    sys.exit(main())
