#!/usr/bin/env python3
"""Fails when a source file, a doc or a script names a path of the tree that is not there.

A comment or a doc that says where something lives ("tests/model/dynamics/test_phase.cpp",
"src/problem/region.cpp") must stay true when files move. Every path that starts with one
of the tree's top folders and appears in a tracked text file is checked; a path that a test
names because it does not exist says so in its name ("no_such", "nonexistent").

Run: check_paths.py REPOSITORY_ROOT  (exit 0: clean; 1: the missing paths, one a line)
"""
import pathlib
import re
import subprocess
import sys

TOP = ("src", "tests", "include", "docs", "scripts", "benchmarks", "problems", "fuzz", "python")
PATH = re.compile(r"(?<![\w/.-])((?:%s)/[\w/.-]*\w)" % "|".join(TOP))
TEXT = re.compile(r"\.(cpp|hpp|h|md|py|sh|txt|json|cmake|in)$")
DELIBERATE = ("no_such", "nonexistent")


def main(root: pathlib.Path) -> int:
    listed = subprocess.run(["git", "-C", str(root), "ls-files"], capture_output=True, text=True)
    if listed.returncode == 0:
        tracked = listed.stdout.split()
    else:  # not a git checkout (an unpacked archive): every file but the build folders'
        tracked = [str(p.relative_to(root)) for p in root.rglob("*")
                   if p.is_file() and not p.relative_to(root).parts[0].startswith(("build", "."))]
    missing = []
    for name in tracked:
        if not (TEXT.search(name) or name.startswith(("scripts/", ".ci/"))):
            continue
        try:
            text = (root / name).read_text()
        except (UnicodeDecodeError, OSError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            for match in PATH.finditer(line):
                path = match.group(1)
                if any(word in path for word in DELIBERATE):
                    continue
                if not (root / path).exists():
                    missing.append(f"{name}:{number}: names {path}, which is not in the tree")
    print("\n".join(missing) if missing else f"every path named in {len(tracked)} files exists")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()))
