#!/usr/bin/env python3
"""Compares two PFM images (realtime_bench --save, raygrid render -o x.pfm) channel by channel.

Usage: bench/image_diff.py A.pfm B.pfm
Prints the largest difference of any channel, where it is, and how many channels differ by more
than 1/4096 (the renderer's allowance for a change of arithmetic) and by any amount.
"""
import struct
import sys


def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        if kind not in (b"PF", b"Pf"):
            sys.exit(f"{path}: not a PFM file (header {kind!r})")
        width, height = map(int, f.readline().split())
        scale = float(f.readline())
        channels = 3 if kind == b"PF" else 1
        count = width * height * channels
        data = f.read(4 * count)
        if len(data) != 4 * count:
            sys.exit(f"{path}: {len(data)} bytes of pixels, expected {4 * count}")
        values = struct.unpack(("<" if scale < 0 else ">") + "f" * count, data)
    return width, height, channels, values


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    wa, ha, ca, a = read_pfm(sys.argv[1])
    wb, hb, cb, b = read_pfm(sys.argv[2])
    if (wa, ha, ca) != (wb, hb, cb):
        sys.exit(f"sizes differ: {wa}x{ha}x{ca} against {wb}x{hb}x{cb}")
    worst, where, over, differ = 0.0, 0, 0, 0
    for i, (x, y) in enumerate(zip(a, b)):
        d = abs(x - y)
        if d > 0:
            differ += 1
        if d > 1 / 4096:
            over += 1
        if d > worst:
            worst, where = d, i
    pixel = where // ca
    print(f"largest channel difference {worst:.3g} at pixel ({pixel % wa}, {pixel // wa}); "
          f"{differ} of {len(a)} channels differ, {over} by more than 1/4096")


if __name__ == "__main__":
    main()
