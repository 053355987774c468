#!/usr/bin/env python3
"""Fuzzes raygrid's scene and image readers: mutated copies of scene files and textures through
`raygrid info` and tiny renders, under AddressSanitizer and UBSan (tools/fuzz-readers.sh builds
that binary). A case fails when the process dies by a signal, a sanitizer reports, it exits with
a status other than 0 or 1, it fails without saying why or without naming the file, or it runs
past the time limit. Failing cases are kept under OUT/failures with the command that ran them.

usage: fuzz_readers.py BINARY OUT [--cases N] [--seed S]
Seeds: the project's scenes (scenes/, tests/data/ray/), an OBJ with its MTL written here, and,
when ../shared/scenes exists, the public .ray scenes with their textures and the heads of small
SPD files (read from there, never copied into the project)."""
import argparse
import os
import random
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "scenes")

OBJ = """# a pyramid on a square base: every kind of index, a quad, relative indices, two groups
mtllib cube.mtl
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
v 0 1.5 0
vt 0 0
vt 1 0
vt 0.5 1
vn 0 -1 0
vn 0 0.55 0.83
usemtl red
g base
f 1//1 2//1 3//1 4//1
g sides
f 4/1/2 3/2/2 5/3/2
f 3/1 2/2 5/3
f -4 -5 -1
f 1 4 5
"""
MTL = "newmtl red\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 20\nd 1\n"

# Tokens that have broken parsers somewhere: non-numbers, overflow, denormals, signs alone.
WEIRD = ["nan", "inf", "-inf", "1e999", "-1e999", "0", "-0", "1e-320", "-1", "99999999999999999999",
         "2147483648", "4294967296", "-2147483649", "x", "", "1.5.5", "0x10", "+", "-", "1e", "#", "{", "}",
         "\"", "3", "-3", "65536", "1e308"]


def seeds():
    """(name, text) of every scene seed, and the folders whose files a scene may name."""
    out, folders = [], []
    def add(path, limit=None):
        with open(path, encoding="latin1") as f:
            text = f.read()
        if limit:
            text = "\n".join(text.split("\n")[:limit])
        out.append((os.path.basename(path), text))
    add(os.path.join(ROOT, "scenes", "default.ray"))
    folders.append(os.path.join(ROOT, "scenes"))
    data = os.path.join(ROOT, "tests", "data", "ray")
    for name in sorted(os.listdir(data)):
        if name.endswith(".ray"):
            add(os.path.join(data, name))
    out.append(("cube.obj", OBJ))
    if os.path.isdir(SHARED):
        for dialect in ("jhu", "uva"):
            d = os.path.join(SHARED, "public", dialect)
            if os.path.isdir(d):
                folders.append(d)
                for name in sorted(os.listdir(d)):
                    if name.endswith(".ray"):
                        add(os.path.join(d, name))
        for name, lines in (("teapot_size6.nff", 400), ("balls_size3.nff", 400), ("rings_size7.nff", 300)):
            p = os.path.join(SHARED, "spd", name)
            if os.path.exists(p):
                add(p, lines)
    return out, folders


def mutate(text, rng):
    lines = text.split("\n")
    for _ in range(rng.randint(1, 4)):
        if not lines:
            lines = [""]
        i = rng.randrange(len(lines))
        toks = lines[i].split(" ")
        op = rng.random()
        if op < 0.35:
            toks[rng.randrange(len(toks))] = rng.choice(WEIRD)
            lines[i] = " ".join(toks)
        elif op < 0.5:
            del toks[rng.randrange(len(toks))]
            lines[i] = " ".join(toks)
        elif op < 0.6:
            del lines[i]
        elif op < 0.7:
            lines.insert(i, lines[rng.randrange(len(lines))])
        elif op < 0.78:
            lines = lines[:i]
        elif op < 0.86:
            toks.insert(rng.randrange(len(toks) + 1), rng.choice(WEIRD))
            lines[i] = " ".join(toks)
        else:
            s = "\n".join(lines)
            k = rng.randrange(len(s) + 1)
            noise = bytes(rng.randrange(256) for _ in range(rng.randint(1, 3))).decode("latin1")
            lines = (s[:k] + noise + s[k:]).split("\n")
    return "\n".join(lines)


def damage(data, rng):
    b = bytearray(data)
    op = rng.random()
    if op < 0.4:  # the header
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(min(len(b), 80))] = rng.randrange(256)
    elif op < 0.7:
        b = b[:rng.randrange(len(b))]
    else:
        for _ in range(rng.randint(1, 20)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    return bytes(b)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("out")
    ap.add_argument("--cases", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    scenes, folders = seeds()
    work = os.path.join(args.out, "work")
    shutil.rmtree(work, ignore_errors=True)
    # Everything a scene may name, beside it: textures and the include tree.
    for folder in folders:
        shutil.copytree(folder, work, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("*.ray", "*.py", "*.md"))
    shutil.copytree(os.path.join(ROOT, "tests", "data", "ray", "include"), os.path.join(work, "include"),
                    dirs_exist_ok=True)
    images = sorted(os.path.relpath(os.path.join(d, f), work) for d, _, fs in os.walk(work) for f in fs
                    if f.lower().endswith((".bmp", ".ppm", ".png", ".jpg", ".tga", ".pfm", ".exr")))
    pristine = {i: open(os.path.join(work, i), "rb").read() for i in images}
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0", UBSAN_OPTIONS="print_stacktrace=1")
    failures = 0
    for n in range(args.cases):
        for i, data in pristine.items():
            with open(os.path.join(work, i), "wb") as f:
                f.write(data)
        name, text = rng.choice(scenes)
        ext = os.path.splitext(name)[1]
        damaged = None
        if images and rng.random() < 0.25:  # an intact scene, a damaged texture
            damaged = rng.choice(images)
            with open(os.path.join(work, damaged), "wb") as f:
                f.write(damage(pristine[damaged], rng))
        else:
            text = mutate(text, rng)
        case = os.path.join(work, "case" + ext)
        with open(case, "w", encoding="latin1") as f:
            f.write(text)
        with open(os.path.join(work, "cube.mtl"), "w", encoding="latin1") as f:
            f.write(mutate(MTL, rng) if name == "cube.obj" and rng.random() < 0.3 else MTL)
        if rng.random() < 0.5:
            cmd = [args.binary, "render", case, "--res", "12", "--spp", "2", "--threads", "1", "-q", "-o",
                   os.path.join(work, "out.png")]
        else:
            cmd = [args.binary, "info", case]
        if ext == ".nff" and rng.random() < 0.5:
            cmd += ["--nff-cones", rng.choice(["0", "3"])]  # exact cones, or the coarsest facets
        try:
            r = subprocess.run(cmd, capture_output=True, timeout=120, env=env)
            err = r.stderr.decode("latin1")
            if r.returncode < 0:
                problem = f"signal {-r.returncode}"
            elif "Sanitizer" in err or "runtime error:" in err:
                problem = "sanitizer"
            elif r.returncode not in (0, 1):
                problem = f"exit {r.returncode}"
            elif r.returncode == 1 and not err.strip():
                problem = "failure without a message"
            elif r.returncode == 1 and "case" not in err and "cube.mtl" not in err and \
                    (damaged is None or os.path.basename(damaged) not in err):
                problem = "error naming no file"
            else:
                problem = None
        except subprocess.TimeoutExpired:
            problem, err = "timeout", ""
        if problem:
            failures += 1
            keep = os.path.join(args.out, "failures", f"{n:05d}")
            os.makedirs(keep, exist_ok=True)
            shutil.copy(case, keep)
            if damaged:
                shutil.copy(os.path.join(work, damaged), keep)
            with open(os.path.join(keep, "what.txt"), "w") as f:
                f.write(f"{problem}\n{' '.join(cmd)}\ndamaged texture: {damaged}\n\n{err}")
            print(f"case {n}: {problem}: {keep}", flush=True)
    print(f"fuzz_readers: {args.cases} cases (seed {args.seed}), {len(scenes)} scene seeds, "
          f"{len(images)} textures: {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
