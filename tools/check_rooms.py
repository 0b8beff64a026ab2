#!/usr/bin/env python3
"""Checks that the includes between rooms are the arrows docs/ARCHITECTURE.md draws.

A room is a top-level folder or a stage folder inside render/. Every
`#include "room/..."` from one room's sources into another's is an arrow; the
arrows must be exactly those the "may use" column of the Folders table lists
(no more, no fewer), and they must not form a cycle.
  tools/check_rooms.py [ROOT]        exit 1 naming each mismatch
  tools/check_rooms.py --self-test   plants each kind of mismatch in a scratch tree
"""
import pathlib
import re
import sys

ROOMS = ["core", "machine", "firmware_host", "render/terrain", "render/mesh", "render/lines",
         "render/scene", "render/gl", "gl", "toolpath", "simulator", "drivers", "viewer", "app"]
UNCHECKED = ("tests/", "bench/")  # they may use every room


def room_of(path):
    best = None
    for r in ROOMS:
        if path == r or path.startswith(r + "/"):
            if best is None or len(r) > len(best):
                best = r
    return best


def table_arrows(doc):
    """{room: set of rooms} from the Folders table's "may use" column."""
    text = doc.read_text()
    section = text.split("## Folders", 1)
    if len(section) < 2:
        sys.exit(f"{doc}: no '## Folders' section")
    arrows = {}
    for line in section[1].splitlines():
        if not line.startswith("|"):
            if arrows:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        m = re.fullmatch(r"`([a-z_/]+)/`", cells[0])
        if not m or m.group(1) not in ROOMS:
            continue
        uses = set(re.findall(r"`([a-z_/]+)/`", cells[-1])) & set(ROOMS)
        arrows[m.group(1)] = uses
    return arrows


def include_arrows(root):
    arrows = {r: {} for r in ROOMS}
    inc = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
    for f in sorted(root.rglob("*")):
        rel = f.relative_to(root).as_posix()
        if f.suffix not in (".h", ".cc") or rel.startswith(UNCHECKED) or "build" in rel.split("/")[0]:
            continue
        src = room_of(rel)
        if src is None:
            continue
        for target in inc.findall(f.read_text(errors="replace")):
            dst = room_of(target)
            if dst is not None and dst != src:
                arrows[src].setdefault(dst, f"{rel} includes {target}")
    return arrows


def cycle(arrows):
    state = {}

    def visit(r, path):
        state[r] = 1
        for d in sorted(arrows.get(r, ())):
            if state.get(d) == 1:
                return path + [r, d]
            if d not in state:
                c = visit(d, path + [r])
                if c:
                    return c
        state[r] = 2
        return None

    for r in sorted(arrows):
        if r not in state:
            c = visit(r, [])
            if c:
                return c[c.index(c[-1]):]
    return None


def problems_of(root):
    doc = root / "docs" / "ARCHITECTURE.md"
    table = table_arrows(doc)
    found = include_arrows(root)
    problems = []
    for r in ROOMS:
        if r not in table:
            problems.append(f"{doc}: the Folders table has no row for `{r}/`")
            continue
        for d, why in sorted(found[r].items()):
            if d not in table[r]:
                problems.append(f"{r}/ uses {d}/ ({why}), which the table does not allow")
        for d in sorted(table[r] - set(found[r])):
            problems.append(f"the table lets {r}/ use {d}/, but no include does: drop it")
    c = cycle(table)
    if c:
        problems.append("the table's arrows form a cycle: " + " -> ".join(c))
    return problems


def self_test():
    """Each planted mismatch is found, and a tree that matches its table passes."""
    import tempfile
    rows = "\n".join(f"| `{r}/` | | {'`core/`' if r == 'toolpath' else ''} |" for r in ROOMS)
    doc = f"# A\n\n## Folders\n\n| folder | what | may use |\n| --- | --- | --- |\n{rows}\n"
    cases = {
        "clean": ({}, 0),
        "an include the table lacks": ({"drivers/x.cc": '#include "toolpath/t.h"\n'}, 1),
        "an arrow no include takes": ({"toolpath/t.h": ""}, 1),
    }
    failed = False
    for name, (extra, want) in cases.items():
        with tempfile.TemporaryDirectory() as d:
            root = pathlib.Path(d)
            (root / "docs").mkdir()
            (root / "docs" / "ARCHITECTURE.md").write_text(doc)
            files = {"toolpath/t.cc": '#include "core/c.h"\n', "core/c.h": ""}
            if name == "an arrow no include takes":
                files = {"toolpath/t.cc": "", "core/c.h": ""}
            files.update(extra)
            for rel, text in files.items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_text(text)
            got = len(problems_of(root))
            if (got > 0) != (want > 0):
                print(f"check_rooms: self-test '{name}': {got} problems, wanted {want}",
                      file=sys.stderr)
                failed = True
    cyc = {"core": {"machine"}, "machine": {"core"}}
    if not cycle(cyc):
        print("check_rooms: self-test: the cycle core -> machine -> core was not found",
              file=sys.stderr)
        failed = True
    return 1 if failed else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    problems = problems_of(root)
    for p in problems:
        print(f"check_rooms: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
