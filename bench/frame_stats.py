#!/usr/bin/env python3
"""Frame dumps of `raygrid view --dump-frames DIR`: per frame, its view, generation, time and the
share of pure black pixels (no sample and no preview: the default scene has no black).
Usage: bench/frame_stats.py DIR [--every N]"""
import struct
import sys
import zlib


def png_rgb(path):
    data = open(path, "rb").read()
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, rows, prev = zlib.decompress(idat), width * 3, [], bytearray(width * 3)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b, c = prev[i], prev[i - 3] if i >= 3 else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, rows


def main():
    folder = sys.argv[1]
    every = int(sys.argv[sys.argv.index("--every") + 1]) if "--every" in sys.argv else 1
    lines = open(folder + "/index.tsv").read().split("\n")
    head = lines[0].split("\t")
    print("frame time_ms view generation finished black_share")
    worst = 0.0
    for n, line in enumerate(l for l in lines[1:] if l):
        if n % every:
            continue
        row = dict(zip(head, line.split("\t")))
        w, h, rows = png_rgb(folder + "/" + row["file"])
        black = sum(1 for r in rows for x in range(w) if r[3 * x] == 0 and r[3 * x + 1] == 0 and r[3 * x + 2] == 0)
        share = black / (w * h)
        worst = max(worst, share)
        print(row["frame"], row["time_ms"], row["view"], row["generation"], row["finished"], f"{share:.4f}")
    print(f"worst black share: {worst:.4f}")


main()
