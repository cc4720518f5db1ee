#!/usr/bin/env python3
"""Writes the small strand files of the tests into OUT (the build tree: no .hair file ships
with lancer, since the public .hair models are not redistributable, so the tests write
their own): valid ones in OUT/ (also the hair fuzz target's seeds) and corrupt ones in
OUT/broken/. CMake runs it at configure time; deterministic.

    python3 tests/data/make_hair_files.py OUT
"""
import os
import struct
import sys


def hair_file(segments, points, thickness=None, transparency=None, colors=None,
              default_segments=0, default_thickness=0.01, strands=None, point_count=None):
    flags = 2 | (1 if segments is not None else 0) | (4 if thickness else 0) | \
        (8 if transparency else 0) | (16 if colors else 0)
    n_strands = strands if strands is not None else len(segments or [])
    header = b"HAIR" + struct.pack("<IIII", n_strands, point_count if point_count is not None else len(points),
                                   flags, default_segments)
    header += struct.pack("<ff3f", default_thickness, 0.0, 0.4, 0.3, 0.2) + b"lancer test".ljust(88, b"\0")
    assert len(header) == 128
    body = b""
    if segments is not None:
        body += struct.pack(f"<{len(segments)}H", *segments)
    for p in points:
        body += struct.pack("<3f", *p)
    for arr in (thickness, transparency):
        if arr:
            body += struct.pack(f"<{len(arr)}f", *arr)
    if colors:
        for c in colors:
            body += struct.pack("<3f", *c)
    return header + body


def write(folder, name, data):
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def main():
    HERE = sys.argv[1]
    BROKEN = os.path.join(HERE, "broken")
    os.makedirs(BROKEN, exist_ok=True)
    # Three wavy strands of 4 segments over x in [-0.5, 0.5], every array.
    points, segments = [], []
    for s in range(3):
        segments.append(4)
        for i in range(5):
            points.append((-0.5 + 0.25 * i, 0.1 * s + 0.03 * (i % 2), 0.0))
    n = len(points)
    good = hair_file(segments, points, [0.02] * n, [0.0] * n, [(0.5, 0.3, 0.1)] * n)
    write(HERE, "three_strands.hair", good)
    write(HERE, "defaults.hair", hair_file(None, points, default_segments=4, strands=3))
    body = struct.pack("<3I", 2, 5, 3) + struct.pack("<2I", 2, 3)
    body += b"".join(struct.pack("<3f", x, 0.0, 0.0) for x in (0.0, 1.0, 0.0, 0.5, 1.0))
    body += struct.pack("<5f", 0.01, 0.01, 0.02, 0.015, 0.01)
    body += b"".join(struct.pack("<3f", 0.2, 0.1, 0.05) for _ in range(5))
    write(HERE, "two_strands.strands", b"LSTRAND1" + body)

    write(BROKEN, "truncated.hair", good[:200])
    write(BROKEN, "zero_strands.hair", hair_file([], []))
    negative = hair_file(segments, points, [0.02] * 7 + [-0.02] + [0.02] * (n - 8))
    write(BROKEN, "negative_thickness.hair", negative)
    write(BROKEN, "segments_mismatch.hair", hair_file([4, 4, 5], points))


if __name__ == "__main__":
    main()
