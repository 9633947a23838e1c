#!/usr/bin/env python3
"""Input-to-paint latency of the workbench window, measured from outside as a user sees it.

Usage (the window already open on an X display, e.g. Xvfb :99 1280x1024):

    DISPLAY=:99 python3 docs/bench/ui_latency.py [--tries 20] [--window-x 0 --window-y 0]

It needs only libX11 and libXtst (ctypes): XTest fakes the pointer, XGetImage reads the
screen. For each try it first orbits the viewport with a short drag (so the view refines at
full resolution, a share per UI frame, while the probe runs), waits a random 0–600 ms, then:

- **menu**: clicks "File" and polls a patch where the menu opens until its pixels change;
  clicks again (the menu closes) and waits for the patch to come back;
- **slider**: presses on the step slider's handle, moves it 12 px and polls the slider's value
  field until it changes; moves back and releases.

Each latency is from the fake event's flush to the first poll that saw the change (polls run
every 2 ms or so). It prints one JSON line per kind: count, median, p90, p95, max (ms).

The positions are those of the default layout at 1400×860 points at the window's top-left
corner (eframe's default window on Xvfb has no decorations); `--window-x/--window-y` shift
them for a window placed elsewhere.
"""

import argparse
import ctypes
import json
import random
import statistics
import sys
import time

x11 = ctypes.cdll.LoadLibrary("libX11.so.6")
xtst = ctypes.cdll.LoadLibrary("libXtst.so.6")
x11.XOpenDisplay.restype = ctypes.c_void_p
x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
x11.XDefaultRootWindow.restype = ctypes.c_ulong
x11.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
x11.XGetImage.restype = ctypes.c_void_p
x11.XGetImage.argtypes = [
    ctypes.c_void_p,
    ctypes.c_ulong,
    ctypes.c_int,
    ctypes.c_int,
    ctypes.c_uint,
    ctypes.c_uint,
    ctypes.c_ulong,
    ctypes.c_int,
]
x11.XFree.argtypes = [ctypes.c_void_p]
x11.XFlush.argtypes = [ctypes.c_void_p]
xtst.XTestFakeMotionEvent.argtypes = [
    ctypes.c_void_p,
    ctypes.c_int,
    ctypes.c_int,
    ctypes.c_int,
    ctypes.c_ulong,
]
xtst.XTestFakeButtonEvent.argtypes = [
    ctypes.c_void_p,
    ctypes.c_uint,
    ctypes.c_int,
    ctypes.c_ulong,
]

Z_PIXMAP = 2
ALL_PLANES = 0xFFFFFFFF


class XImage(ctypes.Structure):
    """The leading fields of Xlib's XImage (enough to find the pixels)."""

    _fields_ = [
        ("width", ctypes.c_int),
        ("height", ctypes.c_int),
        ("xoffset", ctypes.c_int),
        ("format", ctypes.c_int),
        ("data", ctypes.c_void_p),
        ("byte_order", ctypes.c_int),
        ("bitmap_unit", ctypes.c_int),
        ("bitmap_bit_order", ctypes.c_int),
        ("bitmap_pad", ctypes.c_int),
        ("depth", ctypes.c_int),
        ("bytes_per_line", ctypes.c_int),
        ("bits_per_pixel", ctypes.c_int),
    ]


class Screen:
    def __init__(self, dx, dy):
        self.d = x11.XOpenDisplay(None)
        if not self.d:
            sys.exit("ui_latency: cannot open the X display (is DISPLAY set?)")
        self.root = x11.XDefaultRootWindow(self.d)
        self.dx, self.dy = dx, dy

    def patch(self, x, y, w=8, h=8):
        """The raw pixels of a w×h patch at window coordinates (x, y)."""
        p = x11.XGetImage(self.d, self.root, x + self.dx, y + self.dy, w, h, ALL_PLANES, Z_PIXMAP)
        if not p:
            sys.exit("ui_latency: XGetImage failed")
        img = XImage.from_address(p)
        data = ctypes.string_at(img.data, img.bytes_per_line * img.height)
        x11.XFree(img.data)
        x11.XFree(p)
        return data

    def move(self, x, y):
        xtst.XTestFakeMotionEvent(self.d, -1, x + self.dx, y + self.dy, 0)
        x11.XFlush(self.d)

    def button(self, down):
        xtst.XTestFakeButtonEvent(self.d, 1, down, 0)
        x11.XFlush(self.d)

    def wait_change(self, x, y, before, timeout_s=5.0):
        """Polls the patch at (x, y) until it differs from `before`: seconds waited."""
        start = time.perf_counter()
        while time.perf_counter() - start < timeout_s:
            if self.patch(x, y) != before:
                return time.perf_counter() - start
            time.sleep(0.002)
        return None


# Window coordinates (pixels) in the default layout.
FILE_MENU = (18, 12)
MENU_PATCH = (40, 48)
VIEW_CENTRE = (560, 500)
STEP_HANDLE = (418, 92)
STEP_VALUE = (522, 88)


def orbit(s):
    s.move(*VIEW_CENTRE)
    time.sleep(0.03)
    s.button(True)
    for i in range(1, 9):
        s.move(VIEW_CENTRE[0] + 6 * i, VIEW_CENTRE[1] + 2 * i)
        time.sleep(0.015)
    s.button(False)
    s.move(VIEW_CENTRE[0] + 120, VIEW_CENTRE[1] + 200)


def menu_try(s):
    s.move(*FILE_MENU)
    time.sleep(0.1)
    before = s.patch(*MENU_PATCH)
    s.button(True)
    s.button(False)
    opened = s.wait_change(*MENU_PATCH, before)
    time.sleep(0.1)
    s.button(True)
    s.button(False)
    s.wait_change(*MENU_PATCH, s.patch(*MENU_PATCH))
    time.sleep(0.2)
    return opened


def slider_try(s):
    s.move(*STEP_HANDLE)
    time.sleep(0.1)
    s.button(True)
    time.sleep(0.05)
    before = s.patch(*STEP_VALUE, 24, 10)
    s.move(STEP_HANDLE[0] + 12, STEP_HANDLE[1])
    start = time.perf_counter()
    changed = None
    while time.perf_counter() - start < 5.0:
        if s.patch(*STEP_VALUE, 24, 10) != before:
            changed = time.perf_counter() - start
            break
        time.sleep(0.002)
    s.move(*STEP_HANDLE)
    time.sleep(0.1)
    s.button(False)
    time.sleep(0.2)
    return changed


def summary(kind, values):
    ms = sorted(1e3 * v for v in values if v is not None)
    missed = sum(v is None for v in values)
    if not ms:
        return {"kind": kind, "count": 0, "missed": missed}

    def q(p):
        return ms[min(len(ms) - 1, int(round(p * (len(ms) - 1))))]

    return {
        "kind": kind,
        "count": len(ms),
        "missed": missed,
        "median_ms": round(statistics.median(ms), 1),
        "p90_ms": round(q(0.9), 1),
        "p95_ms": round(q(0.95), 1),
        "max_ms": round(ms[-1], 1),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tries", type=int, default=20)
    ap.add_argument("--window-x", type=int, default=0)
    ap.add_argument("--window-y", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--still",
        action="store_true",
        help="no orbit before each try: the latency of a still, converged view",
    )
    args = ap.parse_args()
    random.seed(args.seed)
    s = Screen(args.window_x, args.window_y)
    results = {"menu": [], "slider": []}
    for _ in range(args.tries):
        for kind, probe in (("menu", menu_try), ("slider", slider_try)):
            if args.still:
                time.sleep(0.5)
            else:
                orbit(s)
                time.sleep(random.uniform(0.0, 0.6))
            results[kind].append(probe(s))
    for kind, values in results.items():
        print(json.dumps(summary(kind, values)))


if __name__ == "__main__":
    main()
