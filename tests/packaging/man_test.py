#!/usr/bin/env python3
"""`man penrelief-COMMAND` shows the options `penrelief COMMAND --help` prints,
each with the same description, for every command `penrelief --help` lists
(and `man penrelief` lists the commands).
  man_test.py BINARY MAN_DIR     (MAN_DIR holds man1/)
"""
import os
import re
import subprocess
import sys


def run(args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, **kw).stdout


def help_options(binary, command):
    """{option column: description} from the options block of --help."""
    text = run([binary, command, "--help"])
    block = text.split("\noptions:\n", 1)[1]
    rows = {}
    for line in block.splitlines():
        left, _, right = line.strip().partition("  ")
        rows[left] = right.strip()
    return rows


def man_options(man_dir, page, tags):
    """{option column: description} from the rendered page's options section."""
    env = dict(os.environ, LANG="C", LC_ALL="C", MANWIDTH="400", MAN_KEEP_FORMATTING="")
    text = run(["man", "-M", man_dir, "-P", "cat", page], env=env)
    block = text.split("\n   options:\n", 1)[1].split("\nSEE ALSO\n", 1)[0]
    rows, current = {}, None
    for line in block.splitlines():
        if re.match(r"^ {7}\S", line):
            # A tag short enough to fit before the text's indent (column 14)
            # shares its line with the text ("--keys print every ...").
            current, rest = line.strip(), ""
            for tag in tags:
                if len(tag) < 7 and line[7:].startswith(tag + " ") and line[14:15].strip():
                    current, rest = tag, line[14:]
            rows[current] = rest.strip()
        elif line.strip() and current is not None:
            rows[current] = (rows[current] + " " + line.strip()).strip()
    return rows


def main():
    binary, man_dir = sys.argv[1], sys.argv[2]
    top = run([binary, "--help"])
    commands = re.findall(r"^  ([a-z]+)  +\S", top.split("\ncommands:\n", 1)[1], re.M)
    failures = []
    if len(commands) < 10:
        failures.append(f"--help lists {len(commands)} commands: {commands}")
    env = dict(os.environ, LANG="C", MANWIDTH="400")
    page = run(["man", "-M", man_dir, "-P", "cat", "penrelief"], env=env)
    failures += [f"man penrelief lacks {c}" for c in commands if f"penrelief-{c}(1)" not in page]
    for c in commands:
        want = help_options(binary, c)
        got = man_options(man_dir, f"penrelief-{c}", want)
        for option, text in want.items():
            if got.get(option) != text:
                failures.append(f"man penrelief-{c}: {option!r} reads {got.get(option)!r}, "
                                f"--help says {text!r}")
        failures += [f"man penrelief-{c} has {o!r}, --help has not" for o in got if o not in want]
    for f in failures:
        print(f, file=sys.stderr)
    print(f"man_test: {len(commands)} commands, {len(failures)} mismatches")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
