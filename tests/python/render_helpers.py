"""Shared helpers for the test_render_*.py files: scene builders, a render wrapper that
checks the report's invariants, and the orthographic camera's pixel-to-world map.

The build is found through LANCER_BUILD_DIR (the lancer package itself through
PYTHONPATH=<build>/python), as ctest sets both."""
import math
import os
import pathlib

import numpy as np

import lancer

REPO = pathlib.Path(__file__).resolve().parents[2]


def build_dir():
    return pathlib.Path(os.environ.get("LANCER_BUILD_DIR", REPO / "build")).resolve()


def render(scene_or_dict, spp=1, threads=2, base_dir=None, overrides=()):
    """Loads (if given a dict or a path) and renders; asserts no non-finite samples."""
    scene = scene_or_dict
    if not isinstance(scene, lancer.Scene):
        scene = lancer.load(scene_or_dict, base_dir=base_dir, overrides=list(overrides))
    img = scene.render(spp=spp, threads=threads)
    assert img.report["nonfinite_samples"] == 0, img.report
    assert img.report["rays"]["invalid_rejected"] == 0, img.report["rays"]
    return img


def effect(report, name):
    """The report's effect entry whose name is `name` (or starts with it, for the
    per-light 'shadow_rays lights[i] (...)' entries)."""
    hits = [e for e in report["effects"] if e["name"] == name]
    if not hits:
        hits = [e for e in report["effects"] if e["name"].startswith(name)]
    assert len(hits) == 1, (name, [e["name"] for e in report["effects"]])
    return hits[0]


def phong(kd=0.5, ks=0.0, **extra):
    m = {"type": "phong", "kd": kd, "ks": ks}
    m.update(extra)
    return m


def floor_quad(material, half=5.0, y=0.0, **extra):
    """A square at height y facing +y (edge_u x edge_v = +y)."""
    q = {"type": "quad", "material": material, "corner": [-half, y, half],
         "edge_u": [2 * half, 0, 0], "edge_v": [0, 0, -2 * half]}
    q.update(extra)
    return q


class TopDownOrtho:
    """An orthographic camera at (cx, height_above, cz) looking straight down (-y), with
    up = -z, so image right is +x and image down is +z (right = forward x up)."""

    def __init__(self, width, height, view_height, cx=0.0, cz=0.0, y=5.0):
        self.width, self.height, self.view_height = width, height, view_height
        self.cx, self.cz, self.y = cx, cz, y

    @property
    def pixel(self):
        return self.view_height / self.height

    def camera(self):
        return {"type": "orthographic", "position": [self.cx, self.y, self.cz],
                "look_at": [self.cx, 0.0, self.cz], "up": [0, 0, -1], "height": self.view_height}

    def film(self, **extra):
        f = {"width": self.width, "height": self.height, "spp": 1, "jitter": False, "filter": "box"}
        f.update(extra)
        return f

    def world(self, i, j):
        """World (x, z) that pixel (column i, row j)'s centre ray travels along."""
        x = (i + 0.5 - 0.5 * self.width) * self.pixel
        up = (0.5 * self.height - (j + 0.5)) * self.pixel  # along the camera's up = -z
        return self.cx + x, self.cz - up

    def column_of(self, x):
        return (x - self.cx) / self.pixel + 0.5 * self.width - 0.5

    def row_of(self, z):
        return (z - self.cz) / self.pixel + 0.5 * self.height - 0.5


def point_irradiance(light_pos, intensity, p, n=(0.0, 1.0, 0.0)):
    d = np.asarray(light_pos, float) - np.asarray(p, float)
    r2 = float(d @ d)
    cos = float(d @ np.asarray(n, float)) / math.sqrt(r2)
    return intensity * max(cos, 0.0) / r2


def rel_err(actual, expected):
    return abs(float(actual) - float(expected)) / abs(float(expected))


def drain_pty(master):
    """What is left to read on a pty's master side once the child has exited."""
    import os
    import select
    out = b""
    while select.select([master], [], [], 0.1)[0]:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child side is closed
            break
        if not chunk:
            break
        out += chunk
    return out
