#!/usr/bin/env python3
"""Writes the default scene's textures as binary PPM: run from this folder to regenerate."""
import math

def write_ppm(path, w, h, pixel):
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (w, h))
        f.write(bytes(c for y in range(h) for x in range(w) for c in pixel(x, y)))

# Floor: two-tone checker, one check per half world unit (the plane repeats once per unit).
def checker(x, y):
    return (200, 196, 180) if ((x // 32) + (y // 32)) % 2 == 0 else (70, 74, 86)

# Backdrop: a warm-to-cool gradient with rings, so that orientation and (s, t) are visible.
def backdrop(x, y):
    s, t = x / 255.0, 1.0 - y / 255.0
    ring = 0.5 + 0.5 * math.cos(40.0 * math.hypot(s - 0.3, t - 0.7))
    r = 0.25 + 0.7 * s * (0.6 + 0.4 * ring)
    g = 0.25 + 0.5 * t * (0.6 + 0.4 * ring)
    b = 0.35 + 0.6 * (1.0 - s) * (0.5 + 0.5 * ring)
    return tuple(int(255 * min(1.0, c)) for c in (r, g, b))

write_ppm("checker.ppm", 64, 64, checker)
write_ppm("backdrop.ppm", 256, 256, backdrop)
