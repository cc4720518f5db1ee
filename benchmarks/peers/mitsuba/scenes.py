"""The peer benchmark's scenes, as lancer scene dicts (converted for Mitsuba by convert.py).

  cornell      scenes/cornell.json: the Cornell box, published geometry and RGB reflectances
  whitted      whitted_path.json: scenes/whitted.json re-expressed for path tracing (glass ->
               dielectric, mirror -> aluminium conductor, floor -> diffuse checker; the
               ambient light dropped, the background kept as a constant environment)
  whitted_box  the same with a box pixel filter: lancer importance-samples its pixel filter
               (each pixel averages its own samples) while Mitsuba splats every sample into
               all pixels under its filter; with the 2-pixel Gaussian that gives Mitsuba's
               pixels pi times more (correlated) samples and ~1/pi the variance at equal spp.
               The box filter makes the two estimators the same per pixel.
  spheres10k   10,000 small spheres (diffuse in six colours, rough gold, smooth chrome) on a
               floor under an area light and a dim sky, generated with a fixed seed
  envmap       scenes/envmap.json: the lat-long sky with diffuse, rough gold, glass, chrome
  cornell_fog  the Cornell box filled with fog: a null box around the room (10 mm beyond its
               walls, lamp included; 10 mm of fog stand in front of the open side) holding a
               homogeneous medium of albedo 0.8, forward scattering (g = 0.3), optical depth
               about 0.8 across the room. (A box inset inside the walls, which leaves the lamp
               0.7 mm outside the fog, is where Mitsuba 3.9 and lancer disagree: README.)
  hair_fur     4,000 strands of 6 points (B-spline curves, radii tapering 4 -> 1 mm) standing
               out of a diffuse ball, material `hair` (eumelanin 0.8, beta_m 0.3, beta_n 0.3,
               tilt 2 degrees) against Mitsuba's `hair` BSDF on `bsplinecurve` with the same
               control points (lancer's phantom end points written out), under a point light
               and a dim sky. The strands are written as a .strands file (seed 11).
  vdb_smoke, vdb_cloud  benchmarks/volumes/volume_scenes.py: the shared smoke grid (smoke1.vdb,
               sparse) and the 256^3 procedural cloud (dense) as lancer vdb media (default
               majorant choice, auto: the grid of 8-voxel cells for the smoke, one global
               majorant for the cloud) in null boxes, a directional sun and a
               constant sky, max_depth 16; Mitsuba's heterogeneous medium on the same grid
               (convert.py). The grids and .vol files go to out/peers/mitsuba/volumes/
  medium_sphere a sphere of coloured scattering medium (null boundary; sigma_s 1.0/1.6/2.4,
               sigma_a 0.1, g = 0.5: null collisions in the thinner channels) on a diffuse floor
               under a square area light, with a dim constant sky
"""
import json
import pathlib

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[3]
HERE = pathlib.Path(__file__).resolve().parent


def spheres10k(n=10000, seed=7):
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    spacing = 0.11
    ij = np.stack(np.meshgrid(np.arange(side), np.arange(side), indexing="ij"), -1).reshape(-1, 2)[:n]
    jitter = rng.uniform(-0.025, 0.025, size=(n, 2))
    xz = (ij - (side - 1) / 2) * spacing + jitter
    radius = rng.uniform(0.03, 0.05, size=n)
    lift = rng.uniform(0.0, 0.15, size=n)
    kinds = rng.choice(8, size=n, p=[0.14, 0.14, 0.14, 0.14, 0.14, 0.1, 0.1, 0.1])
    colours = [[0.8, 0.2, 0.15], [0.2, 0.6, 0.25], [0.2, 0.3, 0.8], [0.85, 0.75, 0.2], [0.8, 0.8, 0.8]]
    materials = {f"c{k}": {"type": "diffuse", "reflectance": c} for k, c in enumerate(colours)}
    materials["gold"] = {"type": "conductor", "eta": [0.143, 0.374, 1.442], "k": [3.983, 2.385, 1.603], "roughness": 0.3}
    materials["chrome"] = {"type": "conductor", "eta": [3.1, 3.1, 2.4], "k": [3.3, 3.3, 3.1]}
    materials["teal"] = {"type": "diffuse", "reflectance": [0.1, 0.5, 0.5]}
    materials["floor"] = {"type": "diffuse", "reflectance": 0.5}
    names = ["c0", "c1", "c2", "c3", "c4", "gold", "chrome", "teal"]
    objects = [{"type": "quad", "name": "floor", "material": "floor", "corner": [-8, 0, 8], "edge_u": [16, 0, 0],
                "edge_v": [0, 0, -16]}]
    for (x, z), r, h, k in zip(xz, radius, lift, kinds):
        objects.append({"type": "sphere", "center": [round(float(x), 5), round(float(r + h), 5), round(float(z), 5)],
                        "radius": round(float(r), 5), "material": names[k]})
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 5.5, 9.5], "look_at": [0, 0.2, 0.5], "up": [0, 1, 0], "fov": 40},
        "film": {"width": 320, "height": 240, "spp": 16, "seed": 0, "filter": "box"},
        "background": [0.05, 0.07, 0.1],
        "integrator": {"type": "path", "max_depth": 6},
        "lights": [{"type": "area", "name": "panel", "radiance": [12, 11, 9],
                    "shape": {"type": "quad", "corner": [-2, 6, -2], "edge_u": [0, 0, 4], "edge_v": [4, 0, 0]}}],
        "materials": materials,
        "objects": objects,
    }


def cornell_fog():
    scene = json.loads((REPO / "scenes" / "cornell.json").read_text())
    scene["media"] = {"fog": {"type": "homogeneous", "sigma_a": 0.0003, "sigma_s": 0.0012,
                              "phase": {"type": "hg", "g": 0.3}}}
    scene["objects"].append({"type": "box", "name": "fog volume", "min": [-10, -10, -10], "max": [566, 559, 570],
                             "material": "null", "interior": "fog"})
    return scene


def medium_sphere():
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 1.6, 5], "look_at": [0, 0.9, 0], "fov": 38},
        "film": {"width": 256, "height": 192, "spp": 16, "seed": 0, "filter": "box"},
        "background": [0.03, 0.04, 0.06],
        "integrator": {"type": "path", "max_depth": 16},
        "media": {"cloud": {"type": "homogeneous", "sigma_a": 0.1, "sigma_s": [1.0, 1.6, 2.4],
                            "phase": {"type": "hg", "g": 0.5}}},
        "lights": [{"type": "area", "name": "panel", "radiance": [9, 8.5, 8],
                    "shape": {"type": "quad", "corner": [-0.75, 3.5, -0.75], "edge_u": [1.5, 0, 0],
                              "edge_v": [0, 0, 1.5]}}],  # edge_u x edge_v = -y: facing down
        "materials": {"floor": {"type": "diffuse", "reflectance": [0.6, 0.6, 0.55]}},
        "objects": [
            {"type": "quad", "name": "floor", "material": "floor", "corner": [-6, 0, 6], "edge_u": [12, 0, 0],
             "edge_v": [0, 0, -12]},
            {"type": "sphere", "name": "cloud", "center": [0, 1, 0], "radius": 1, "material": "null",
             "interior": "cloud"},
        ],
    }


def write_strands(path, counts, points, radii):
    """lancer's .strands format (docs/hair.md): magic, strands, points, flags (radii), counts,
    points, radii."""
    import struct
    with open(path, "wb") as f:
        f.write(b"LSTRAND1" + struct.pack("<3I", len(counts), len(points), 1))
        f.write(np.asarray(counts, "<u4").tobytes())
        f.write(np.asarray(points, "<f4").tobytes())
        f.write(np.asarray(radii, "<f4").tobytes())


def hair_fur(n=4000, seed=11):
    rng = np.random.default_rng(seed)
    out = REPO / "out" / "peers" / "mitsuba"
    out.mkdir(parents=True, exist_ok=True)
    z = rng.uniform(-0.2, 1.0, n)  # roots over the upper part of the ball
    phi = rng.uniform(0, 2 * np.pi, n)
    normal = np.stack([np.sqrt(1 - z * z) * np.cos(phi), z, np.sqrt(1 - z * z) * np.sin(phi)], -1)
    centre, radius, length, k = np.array([0.0, 0.5, 0.0]), 0.5, 0.25, 6
    direction = normal + rng.normal(0, 0.25, (n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    f = np.linspace(0, 1, k)
    points = centre + normal[:, None, :] * radius + direction[:, None, :] * (length * f)[None, :, None]
    points[:, :, 1] -= 0.06 * (f ** 2)[None, :]  # a little droop
    radii = np.broadcast_to(0.004 + (0.001 - 0.004) * f, (n, k))
    write_strands(out / "hair_fur.strands", [k] * n, points.reshape(-1, 3), radii.reshape(-1))
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 1.3, 2.4], "look_at": [0, 0.55, 0], "fov": 40},
        "film": {"width": 256, "height": 256, "spp": 16, "seed": 0, "filter": "box"},
        "integrator": {"type": "path", "max_depth": 8},
        "lights": [{"type": "point", "position": [2, 3, 2], "intensity": 12},
                   {"type": "environment", "radiance": [0.15, 0.17, 0.2]}],
        "materials": {"ball": {"type": "diffuse", "reflectance": [0.5, 0.4, 0.3]},
                      "hair": {"type": "hair", "eumelanin": 0.8, "beta_m": 0.3, "beta_n": 0.3, "alpha": 2},
                      "floor": {"type": "diffuse", "reflectance": 0.5}},
        "objects": [
            {"type": "quad", "name": "floor", "material": "floor", "corner": [-4, 0, 4], "edge_u": [8, 0, 0],
             "edge_v": [0, 0, -8]},
            {"type": "sphere", "name": "ball", "center": [0, 0.5, 0], "radius": 0.5, "material": "ball"},
            {"type": "hair", "name": "fur", "file": "hair_fur.strands", "basis": "bspline", "material": "hair"},
        ],
    }


def load(name):
    """(scene dict, base_dir) of a benchmark scene."""
    if name == "cornell":
        return json.loads((REPO / "scenes" / "cornell.json").read_text()), REPO / "scenes"
    if name == "whitted":
        return json.loads((HERE / "whitted_path.json").read_text()), HERE
    if name == "whitted_box":
        scene = json.loads((HERE / "whitted_path.json").read_text())
        scene["film"]["filter"] = "box"
        return scene, HERE
    if name == "spheres10k":
        return spheres10k(), HERE
    if name == "envmap":
        return json.loads((REPO / "scenes" / "envmap.json").read_text()), REPO / "scenes"
    if name == "cornell_fog":
        return cornell_fog(), REPO / "scenes"
    if name == "medium_sphere":
        return medium_sphere(), HERE
    if name == "hair_fur":
        return hair_fur(), REPO / "out" / "peers" / "mitsuba"
    if name in ("vdb_smoke", "vdb_cloud"):
        return volume_scene(name[4:])
    raise KeyError(name)


def volume_scene(which):
    """benchmarks/volumes/volume_scenes.py's smoke (the shared smoke1.vdb) or 256^3 cloud,
    with lancer's default majorant choice (auto: the grid for the smoke, one global majorant
    for the dense cloud); FileNotFoundError when the smoke grid is absent."""
    import sys
    sys.path.insert(0, str(REPO / "benchmarks" / "volumes"))
    import volume_scenes
    out = REPO / "out" / "peers" / "mitsuba" / "volumes"
    out.mkdir(parents=True, exist_ok=True)
    made = volume_scenes.smoke(out) if which == "smoke" else volume_scenes.cloud(out)
    if made is None:
        raise FileNotFoundError(f"{volume_scenes.assets_dir() / 'volumes' / 'smoke1.vdb'} is absent "
                                "(set LANCER_ASSETS to the folder holding volumes/smoke1.vdb)")
    return made[0], out


NAMES = ["cornell", "whitted", "whitted_box", "spheres10k", "envmap", "cornell_fog", "medium_sphere", "hair_fur",
         "vdb_smoke", "vdb_cloud"]
