#!/usr/bin/env python3
"""Inputs that stress the worst cases of the pipeline's steps (bench/hard_inputs.sh):
fans of very high valence (the caps of CAD and STL exports), a zigzag boundary whose every
vertex is a corner, and a long box of twelve triangles.

usage: hard_inputs.py OUT_DIR    (writes the OFF files, prints "file N options" per case)
"""
import math
import os
import sys


def write_off(path, vertices, faces):
    with open(path, "w") as f:
        f.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
        for p in vertices:
            f.write("%.17g %.17g %.17g\n" % p)
        for t in faces:
            f.write("3 %d %d %d\n" % t)


def double_cone(k):
    """Two flat cones on one rim of k vertices, each fanned from its apex (apex first: index 0)."""
    v = [(0.0, 0.0, 0.3)]
    v += [(math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k), 0.0) for i in range(k)]
    v.append((0.0, 0.0, -0.3))
    f = []
    for i in range(k):
        u, w = 1 + i, 1 + (i + 1) % k
        f += [(0, u, w), (k + 1, w, u)]
    return v, f


def zigzag_disk(k):
    """A flat disk fanned from its centre, an inner ring, and a rim that zigzags (radii 1 and 0.99)."""
    v = [(0.0, 0.0, 0.0)]
    v += [(0.8 * math.cos(2 * math.pi * i / k), 0.8 * math.sin(2 * math.pi * i / k), 0.0) for i in range(k)]
    for i in range(k):
        r = 1.0 if i % 2 == 0 else 0.99
        v.append((r * math.cos(2 * math.pi * i / k), r * math.sin(2 * math.pi * i / k), 0.0))
    f = []
    for i in range(k):
        a, b, c, d = 1 + i, 1 + (i + 1) % k, 1 + k + i, 1 + k + (i + 1) % k
        f += [(0, a, b), (a, c, d), (a, d, b)]
    return v, f


def long_box(length):
    """A box length x 1 x 1 of twelve triangles."""
    v = [(x, y, z) for x in (0.0, length) for y in (0.0, 1.0) for z in (0.0, 1.0)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, f


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    cases = [
        ("double_cone_65536.off", double_cone(65536), "2000", ""),
        ("zigzag_disk_20000.off", zigzag_disk(20000), "20000", "--features 40"),
        ("long_box_100.off", long_box(100.0), "80000", "--features 40"),
    ]
    for name, (vertices, faces), n, options in cases:
        write_off(os.path.join(out, name), vertices, faces)
        print(name, n, options)


if __name__ == "__main__":
    main()
