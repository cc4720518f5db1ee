"""Writes the data of scenes/textures.json (run from the repository):

    PYTHONPATH=build/python .venv/bin/python scenes/data/make_textures_data.py

- vase.obj: a vase turned on a lathe, the shape of the seed's Figure 3.6-4. Its profile
  (radius against height) runs up the outside from the centre of the foot, over the lip and
  down the inside of the neck, so the surface is closed. 40 segments around, 37 points
  along the profile; positions, normals from the profile's tangent, and (u, v) with u
  around from +x and v along the profile. Height 2, base at y = 0, axis y.
- poster.png: a 128 x 128 sRGB picture for the image-mapped quad: a tiled mosaic of
  coloured squares with dark grout, a bright border and a diagonal band, so that filtering,
  orientation (v = 0 at the bottom row) and colour space all show.
"""
import math
import pathlib

import numpy as np

import lancer

HERE = pathlib.Path(__file__).resolve().parent
SEGMENTS = 40

# (radius, height) control points of the outside, foot to lip.
OUTSIDE = [(0.0, 0.0), (0.30, 0.0), (0.34, 0.06), (0.30, 0.16), (0.46, 0.45), (0.60, 0.80),
           (0.56, 1.10), (0.36, 1.42), (0.22, 1.64), (0.21, 1.80), (0.30, 1.97), (0.33, 2.0)]
WALL = 0.03


def catmull_rom(points, per_span):
    """A smooth curve through the points (uniform Catmull-Rom, ends repeated)."""
    pts = [points[0]] + points + [points[-1]]
    out = []
    for i in range(1, len(pts) - 2):
        p0, p1, p2, p3 = (np.array(pts[k]) for k in (i - 1, i, i + 1, i + 2))
        for s in range(per_span):
            t = s / per_span
            out.append(0.5 * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t
                              + (-p0 + 3 * p1 - 3 * p2 + p3) * t ** 3))
    out.append(np.array(points[-1]))
    return out


def profile():
    outside = catmull_rom(OUTSIDE[1:], 3)
    lip_r, lip_y = OUTSIDE[-1]
    inside = [np.array([lip_r - WALL, lip_y - 0.01]), np.array([0.19, 1.80]), np.array([0.19, 1.62]),
              np.array([0.10, 1.58]), np.array([0.0, 1.57])]
    return [np.array(OUTSIDE[0])] + outside + inside


def write_vase(path):
    prof = profile()
    # Arc length along the profile for v, and the profile's normal from its tangent.
    lengths = np.concatenate([[0], np.cumsum([np.linalg.norm(b - a) for a, b in zip(prof, prof[1:])])])
    v = lengths / lengths[-1]
    normals2d = []
    for k in range(len(prof)):
        a, b = prof[max(k - 1, 0)], prof[min(k + 1, len(prof) - 1)]
        t = b - a
        n = np.array([t[1], -t[0]])  # the tangent turned clockwise: outwards for this direction of travel
        normals2d.append(n / np.linalg.norm(n))
    lines = ["# vase for scenes/textures.json, written by make_textures_data.py"]
    for k, (r, y) in enumerate(prof):
        for s in range(SEGMENTS + 1):
            phi = 2 * math.pi * s / SEGMENTS
            lines.append(f"v {r * math.cos(phi):.5f} {y:.5f} {-r * math.sin(phi):.5f}")
    for k in range(len(prof)):
        for s in range(SEGMENTS + 1):
            lines.append(f"vt {s / SEGMENTS:.5f} {v[k]:.5f}")
    for k, (nr, ny) in enumerate(normals2d):
        for s in range(SEGMENTS + 1):
            phi = 2 * math.pi * s / SEGMENTS
            lines.append(f"vn {nr * math.cos(phi):.5f} {ny:.5f} {-nr * math.sin(phi):.5f}")
    row = SEGMENTS + 1
    for k in range(len(prof) - 1):
        for s in range(SEGMENTS):
            a, b, c, d = k * row + s + 1, k * row + s + 2, (k + 1) * row + s + 2, (k + 1) * row + s + 1
            # Counter-clockwise seen from outside (u increases towards -z from +x).
            for tri in ((a, b, c), (a, c, d)):
                if prof[k][0] == 0 and tri == (a, b, c):
                    continue  # the degenerate triangle at an axis point
                if prof[k + 1][0] == 0 and tri == (a, c, d):
                    continue
                lines.append("f " + " ".join(f"{i}/{i}/{i}" for i in tri))
    path.write_text("\n".join(lines) + "\n")
    print(f"wrote {path} ({len(prof) * row} vertices)")


def write_poster(path):
    n = 128
    y, x = np.mgrid[0:n, 0:n] + 0.5
    rng = np.random.default_rng(7)
    palette = np.array([[0.85, 0.25, 0.15], [0.95, 0.75, 0.2], [0.2, 0.55, 0.8], [0.25, 0.65, 0.35],
                        [0.9, 0.9, 0.85]])
    tile = 16
    colours = palette[rng.integers(0, len(palette), size=(n // tile, n // tile))]
    img = colours[(y // tile).astype(int), (x // tile).astype(int)]
    grout = ((x % tile) < 1.5) | ((y % tile) < 1.5)
    img[grout] = 0.08
    band = np.abs((x - (n - y))) < 6  # a diagonal from the bottom-left to the top-right
    img[band] = img[band] * 0.3 + 0.7
    border = (x < 4) | (y < 4) | (x > n - 4) | (y > n - 4)
    img[border] = [0.95, 0.95, 0.95]
    img[(y > n - 4) & (x < 24)] = [0.9, 0.1, 0.1]  # a red mark at the bottom-left corner
    # write_image takes linear values and writes PNG through the sRGB display transform.
    srgb = img
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    lancer.write_image(linear.astype(np.float32), path)
    print(f"wrote {path}")


if __name__ == "__main__":
    write_vase(HERE / "vase.obj")
    write_poster(HERE / "poster.png")
