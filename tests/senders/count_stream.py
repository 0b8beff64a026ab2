#!/usr/bin/env python3
"""A character-counting G-code streamer for GRBL 1.1, standard library only.

It is a sender this project did not build into penrelief: it opens a serial
port or pty in raw mode, keeps at most the device's receive buffer (128 bytes)
of unanswered lines on the wire, and matches every `ok` and `error:N` to the
oldest line in flight. At the end it polls `?` until the machine is Idle.

    count_stream.py --port /dev/pts/7 --job job.gcode
    count_stream.py --serve build/app/penrelief [--job job.gcode | --strokes N]

With --serve it starts `penrelief simulate --pty --speed 0` itself, streams the
job (or a seeded job of N strokes), ends the plotter with SIGTERM and checks
the plotter's own report: every line received and answered ok, no byte lost,
the pen-down length the job draws. Exit status 0 when all of that holds.
"""

import argparse
import json
import math
import os
import random
import select
import signal
import subprocess
import sys
import tempfile
import termios
import time
import tty



class Port:
    """A raw tty: bytes out, lines in."""

    def __init__(self, path):
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self.fd)
        attrs = termios.tcgetattr(self.fd)
        attrs[4] = attrs[5] = termios.B115200
        termios.tcsetattr(self.fd, termios.TCSANOW, attrs)
        self.pending = b""

    def write(self, data):
        while data:
            select.select([], [self.fd], [], 1.0)
            try:
                data = data[os.write(self.fd, data):]
            except BlockingIOError:
                pass

    def line(self, timeout):
        """The next non-empty reply line, or None after `timeout` seconds."""
        end = time.monotonic() + timeout
        while True:
            while b"\n" in self.pending:
                raw, self.pending = self.pending.split(b"\n", 1)
                text = raw.strip(b"\r").decode("ascii", "replace")
                if text:
                    return text
            left = end - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([self.fd], [], [], left)
            if ready:
                chunk = os.read(self.fd, 4096)
                if not chunk:
                    raise EOFError("the port closed")
                self.pending += chunk

    def close(self):
        os.close(self.fd)


def clean(line):
    """A G-code line as it goes on the wire: no comments, no blanks."""
    out, depth = [], 0
    for c in line:
        if c == "(":
            depth += 1
        elif c == ")" and depth:
            depth -= 1
        elif c == ";" and not depth:
            break
        elif not depth and not c.isspace():
            out.append(c.upper())
    return "".join(out)


def connect(port, timeout=3.0):
    """Finds GRBL: a status or a banner, then a soft reset for a clean start."""
    port.write(b"?")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        reply = port.line(deadline - time.monotonic())
        if reply is None:
            break
        if reply.startswith("<") or reply.startswith("Grbl "):
            break
    port.write(b"\x18")
    while True:
        reply = port.line(timeout)
        if reply is None:
            raise RuntimeError("no GRBL banner after a soft reset")
        if reply.startswith("Grbl "):
            return reply


def stream(port, lines, rx_buffer=128, poll_s=0.2, log=None):
    """Character counting: returns (oks, errors, most bytes in flight)."""
    in_flight = []  # byte counts of the sent, unanswered lines, oldest first
    sent = oks = most = 0
    errors = []
    next_poll = time.monotonic()
    while sent < len(lines) or in_flight:
        while sent < len(lines):
            data = (lines[sent] + "\n").encode("ascii")
            if sum(in_flight) + len(data) > rx_buffer:
                break
            port.write(data)
            in_flight.append(len(data))
            most = max(most, sum(in_flight))
            sent += 1
        now = time.monotonic()
        if now >= next_poll:
            port.write(b"?")
            next_poll = now + poll_s
        reply = port.line(min(5.0, max(0.0, next_poll - now)))
        if reply is None:
            continue
        if reply == "ok" or reply.startswith("error:"):
            if not in_flight:
                raise RuntimeError("a reply with no line in flight: " + reply)
            in_flight.pop(0)
            if reply == "ok":
                oks += 1
            else:
                errors.append((oks + len(errors), reply))
        elif reply.startswith("ALARM:"):
            raise RuntimeError("the machine raised " + reply)
        elif log and not reply.startswith("<"):
            log(reply)
    return oks, errors, most


def wait_idle(port, timeout=60.0):
    deadline = time.monotonic() + timeout
    idle = 0
    while time.monotonic() < deadline:
        port.write(b"?")
        reply = port.line(1.0)
        if reply and reply.startswith("<"):
            idle = idle + 1 if reply.startswith("<Idle|") else 0
            if idle == 2:  # two reports: nothing was left in the planner
                return reply
        time.sleep(0.05)
    raise RuntimeError("the machine did not come to rest")


def seeded_job(strokes, seed=7):
    """A servo-pen job of short random polylines, and the length it inks."""
    rng = random.Random(seed)
    lines, inked = ["G21G90", "M5", "G4P0.15"], 0.0
    for _ in range(strokes):
        x, y, heading = rng.uniform(20, 190), rng.uniform(20, 270), rng.uniform(0, 6.3)
        lines += ["G0X%.3fY%.3f" % (x, y), "M3S1000", "G4P0.15"]
        for _ in range(10):
            heading += rng.uniform(-0.8, 0.8)
            nx = min(205.0, max(5.0, x + 2.5 * math.cos(heading)))
            ny = min(292.0, max(5.0, y + 2.5 * math.sin(heading)))
            nx, ny = round(nx, 3), round(ny, 3)
            inked += math.hypot(nx - x, ny - y)
            x, y = nx, ny
            lines.append("G1X%.3fY%.3fF3000" % (x, y))
        lines += ["M5", "G4P0.15"]
    lines += ["G0X0Y0", "M2"]
    return lines, inked


def serve_and_check(args):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "report.json")
        server = subprocess.Popen(
            [args.serve, "simulate", "--pty", "--speed", "0", "--report", report],
            stdout=subprocess.PIPE, text=True)
        device = server.stdout.readline().strip()
        try:
            if args.job:
                with open(args.job) as f:
                    lines = [c for c in (clean(l) for l in f) if c and c != "%"]
                inked = None
            else:
                lines, inked = seeded_job(args.strokes)
            ok = run(device, lines, args)
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(timeout=30)
        with open(report) as f:
            r = json.load(f)
    checks = [
        ("lines received", r["lines_received"], len(lines)),
        ("ok replies", r["ok_replies"], len(lines)),
        ("error replies", r["error_replies"], 0),
        ("bytes lost", r["bytes_lost"], 0),
        ("alarms", r["alarms"], 0),
    ]
    for name, got, want in checks:
        print("%-14s %s (want %s)" % (name, got, want))
        ok = ok and got == want
    if inked is not None:
        # The machine moves on whole steps (1/80 mm): each point within a step.
        tol = 0.0125 * args.strokes * 10
        print("pen down       %.3f mm (the job: %.3f mm, within %.3f)" %
              (r["pen_down_mm"], inked, tol))
        ok = ok and abs(r["pen_down_mm"] - inked) <= tol
    return ok


def run(device, lines, args):
    port = Port(device)
    try:
        banner = connect(port)
        start = time.monotonic()
        oks, errors, most = stream(port, lines, args.rx_buffer,
                                   log=(lambda m: print("device:", m)) if args.verbose else None)
        last = wait_idle(port)
        wall = time.monotonic() - start
    finally:
        port.close()
    print("%s: %d lines, %d ok, %d errors, at most %d bytes in flight, %.2f s; %s" %
          (banner, len(lines), oks, len(errors), most, wall, last))
    for at, reply in errors[:5]:
        print("line %d (%s): %s" % (at + 1, lines[at], reply))
    return oks == len(lines) and not errors and most <= args.rx_buffer


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--port", help="the device (serial port or pty)")
    where.add_argument("--serve", metavar="PENRELIEF",
                       help="start penrelief's served plotter and check its report")
    p.add_argument("--job", help="a G-code file (default with --serve: a seeded job)")
    p.add_argument("--strokes", type=int, default=40, help="strokes of the seeded job")
    p.add_argument("--rx-buffer", type=int, default=128, help="the device's receive buffer")
    p.add_argument("--verbose", action="store_true")
    args = p.parse_args()
    if args.serve:
        return 0 if serve_and_check(args) else 1
    if not args.job:
        p.error("--port needs --job")
    with open(args.job) as f:
        lines = [c for c in (clean(l) for l in f) if c and c != "%"]
    return 0 if run(args.port, lines, args) else 1


if __name__ == "__main__":
    sys.exit(main())
