#!/usr/bin/env python3
"""Compares two penrelief SVG drawings as the Figure 13 golden test does.

Per layer: total length and ink (length x stroke width), and the change
between them. Over all layers: the share of each drawing, sampled every
0.1 mm, that lies within 0.25 mm of the other (the golden test asks 98% both
ways). For a change that moves a drawing: compare it with the old one, then
look at both.
  tools/compare_drawings.py OLD.svg NEW.svg    a table; exit 1 below 98% either way
  tools/compare_drawings.py --self-test        a drawing against itself and moved 1 mm
"""
import math
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections import defaultdict

STEP_MM = 0.1
RADIUS_MM = 0.25
WANTED = 0.98
SVG = "{http://www.w3.org/2000/svg}"
LABEL = "{http://www.inkscape.org/namespaces/inkscape}label"


def load(path):
    """{layer: [(width, [(x, y), ...]), ...]} from the polylines of each layer group."""
    layers = defaultdict(list)
    for group in ET.parse(path).getroot().iter(SVG + "g"):
        name = group.get(LABEL, group.get("id", ""))
        for line in group.findall(SVG + "polyline"):
            points = [tuple(map(float, p.split(","))) for p in line.get("points", "").split()]
            layers[name].append((float(line.get("stroke-width", "0")), points))
    return layers


def samples(lines):
    """Points every STEP_MM along the lines, their total length and ink."""
    out, length, ink = [], 0.0, 0.0
    for width, pts in lines:
        for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
            d = math.hypot(x1 - x0, y1 - y0)
            length += d
            ink += d * width
            n = max(1, int(d / STEP_MM))
            out.extend((x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n))
        if pts:
            out.append(pts[-1])
    return out, length, ink


def share_within(points, other):
    """The share of `points` within RADIUS_MM of a point of `other` (a grid of cells)."""
    if not points:
        return 1.0
    cells = defaultdict(list)
    for p in other:
        cells[(int(p[0] // RADIUS_MM), int(p[1] // RADIUS_MM))].append(p)
    r2, near = RADIUS_MM * RADIUS_MM, 0
    for x, y in points:
        cx, cy = int(x // RADIUS_MM), int(y // RADIUS_MM)
        near += any((qx - x) ** 2 + (qy - y) ** 2 <= r2
                    for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                    for qx, qy in cells.get((cx + dx, cy + dy), ()))
    return near / len(points)


def percent(a, b):
    return f"{100.0 * (b / a - 1.0):+.1f}%" if a else "-"


def compare(old_path, new_path, out=sys.stdout):
    """Prints the table; returns the two shares (old near new, new near old)."""
    old, new = load(old_path), load(new_path)
    all_old, all_new = [], []
    print("| layer | length old mm | length new mm | change | ink change |", file=out)
    print("|---|---:|---:|---:|---:|", file=out)
    for name in sorted(set(old) | set(new)):
        so, lo, io = samples(old.get(name, []))
        sn, ln, inew = samples(new.get(name, []))
        all_old += so
        all_new += sn
        print(f"| {name} | {lo:.0f} | {ln:.0f} | {percent(lo, ln)} | {percent(io, inew)} |",
              file=out)
    a, b = share_within(all_old, all_new), share_within(all_new, all_old)
    print(f"old within {RADIUS_MM} mm of new: {100 * a:.1f}%; "
          f"new within {RADIUS_MM} mm of old: {100 * b:.1f}%", file=out)
    return a, b


def self_test():
    def drawing(dy):  # lines 2 mm apart; moved by 1 mm, each is 1 mm from the others
        lines = "".join(
            f'<polyline stroke-width="0.3" points="10,{y + dy} 60,{y + dy + 5}"/>'
            for y in range(10, 60, 2))
        return ('<svg xmlns="http://www.w3.org/2000/svg" '
                'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape">'
                f'<g inkscape:label="form-lines">{lines}</g></svg>')
    with tempfile.TemporaryDirectory() as d:
        paths = {}
        for name, dy in (("a", 0.0), ("b", 1.0)):
            paths[name] = f"{d}/{name}.svg"
            with open(paths[name], "w") as f:
                f.write(drawing(dy))
        with open(f"{d}/log", "w") as log:
            same = compare(paths["a"], paths["a"], log)
            moved = compare(paths["a"], paths["b"], log)
    ok = same == (1.0, 1.0) and max(moved) < 0.1
    print("compare_drawings self-test:", "ok" if ok else f"FAILED {same} {moved}")
    return 0 if ok else 1


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    for path in argv[1:]:
        try:
            ET.parse(path)
        except (OSError, ET.ParseError) as e:
            print(f"compare_drawings: {path}: {e}", file=sys.stderr)
            return 2
    a, b = compare(argv[1], argv[2])
    return 0 if min(a, b) >= WANTED else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
