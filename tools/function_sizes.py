#!/usr/bin/env python3
"""Function lengths in the project's C++ (outside tests), from universal-ctags.

  tools/function_sizes.py [--over N] [--check]
Prints the median and p90 function length, the count over 80 and over 150
lines, and each function over N lines (default 80), longest first. With
--check, exits 1 when a function is over 150 lines or more than 8 are over 80
(issue 27's bounds).
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
SKIP = ("tests/", "build")


def functions():
    files = [p for p in subprocess.check_output(["git", "ls-files", "--cached", "--others", "--exclude-standard", "*.cc", "*.h"], cwd=ROOT,
                                                text=True).split()
             if not p.startswith(SKIP)]
    out = subprocess.check_output(
        ["ctags", "--languages=C++", "--langmap=C++:.h.cc", "--kinds-C++=f", "--fields=+ne",
         "--output-format=json", "-f", "-"] + files, cwd=ROOT, text=True)
    for line in out.splitlines():
        tag = json.loads(line)
        if "end" in tag and "line" in tag:
            yield tag["end"] - tag["line"] + 1, f'{tag["path"]}:{tag["line"]} {tag["name"]}'


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--over", type=int, default=80)
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    fs = sorted(functions(), reverse=True)
    sizes = [n for n, _ in fs]
    p90 = sorted(sizes)[int(0.9 * (len(sizes) - 1))]
    over80 = sum(n > 80 for n in sizes)
    over150 = sum(n > 150 for n in sizes)
    print(f"{len(sizes)} functions: median {statistics.median(sizes):.0f} lines, p90 {p90}, "
          f"{over80} over 80, {over150} over 150")
    for n, where in fs:
        if n > a.over:
            print(f"{n:5d}  {where}")
    if a.check and (over150 > 0 or over80 > 8):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
