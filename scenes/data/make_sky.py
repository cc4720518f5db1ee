"""Writes scenes/data/sky.exr: a small lat-long HDR environment for scenes/envmap.json and
the tests. 256 x 128 texels, linear Rec.709, +y up, u = 0 at -z increasing towards +x
(lancer's and Mitsuba's convention). A blue gradient sky, a darker ground, and a sun of
angular radius 2.5 degrees at 30 degrees elevation, towards u = 0.3 (between +x and +z),
anti-aliased by 8 x 8 supersampling of each texel. Run from the repository:

    PYTHONPATH=build/python .venv/bin/python scenes/data/make_sky.py
"""
import math
import pathlib

import numpy as np

import lancer

W, H, SS = 256, 128, 8
SUN_U, SUN_ELEVATION, SUN_RADIUS = 0.3, math.radians(30), math.radians(2.5)
SUN_RADIANCE = np.array([900.0, 780.0, 620.0])


def direction(u, v):
    phi, theta = 2 * math.pi * u, math.pi * v
    return np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), -np.sin(theta) * np.cos(phi)], -1)


def radiance(d):
    y = d[..., 1:2]
    zenith, horizon, ground = np.array([0.15, 0.3, 0.8]), np.array([0.8, 0.85, 0.95]), np.array([0.18, 0.15, 0.12])
    t = np.clip(y, 0, 1) ** 0.5
    sky = horizon * (1 - t) + zenith * t
    out = np.where(y > 0, sky, ground * (1 + 0.5 * np.clip(-y, 0, 1)))
    sun = direction(SUN_U, 0.5 - SUN_ELEVATION / math.pi)
    cos = d @ sun
    return out + np.where(cos[..., None] > math.cos(SUN_RADIUS), SUN_RADIANCE, 0.0)


def main():
    offsets = (np.arange(SS) + 0.5) / SS
    u = (np.arange(W)[None, :, None, None] + offsets[None, None, None, :]) / W
    v = (np.arange(H)[:, None, None, None] + offsets[None, None, :, None]) / H
    d = direction(np.broadcast_to(u, (H, W, SS, SS)), np.broadcast_to(v, (H, W, SS, SS)))
    img = radiance(d).mean(axis=(2, 3)).astype(np.float32)
    out = pathlib.Path(__file__).resolve().parent / "sky.exr"
    lancer.write_image(img, out)
    print(out, img.shape, "mean", img.reshape(-1, 3).mean(0), "max", img.max())


if __name__ == "__main__":
    main()
