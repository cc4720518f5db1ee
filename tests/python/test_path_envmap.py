"""The environment light: its lat-long convention, its importance sampling, and what
whitted makes of it and of the new materials.

  - Convention (contract: +y up, u = 0 at -z going towards +x): a camera ray towards the
    centre of each texel of a synthetic 8 x 4 map sees exactly that texel, under path and
    whitted; `rotate` turns the map about +y (right-handed) and `scale` multiplies it.
  - Importance sampling: a diffuse sphere inside scenes/data/sky.exr (a sky with a small,
    very bright sun) renders (R / pi) times the irradiance, integrated here over the
    texels in numpy. Per pixel within 5 standard errors, on average within 1%.
  - whitted: rays that leave the scene see the environment (a mirror ball reflects it,
    identically under path); a dielectric is kr = F, kt = 1 - F per hit, so a glass ball
    in a uniform environment vanishes (the Fresnel weights sum to 1); a conductor is
    kr = F (reflectance 0.6 renders 0.6 L).
"""
import math

import numpy as np
import pytest

import lancer
from render_helpers import REPO, render

W, H = 8, 4


def synthetic_map(path):
    img = np.zeros((H, W, 3), np.float32)
    for j in range(H):
        for i in range(W):
            img[j, i] = [i + 1, j + 1, 0.5 + 0.25 * ((i + j) % 2)]
    lancer.write_image(img, path)
    return img


def texel_direction(u, v, rotate_deg=0.0):
    phi, theta = 2 * math.pi * u, math.pi * v
    d = np.array([math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)])
    a = math.radians(rotate_deg)  # right-handed about +y: x -> (cos a, 0, -sin a)
    return np.array([math.cos(a) * d[0] + math.sin(a) * d[2], d[1], -math.sin(a) * d[0] + math.cos(a) * d[2]])


def looking(direction, env, integrator="path"):
    up = [0, 0, 1] if abs(direction[1]) > 0.9 else [0, 1, 0]
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 0, 0], "look_at": list(map(float, direction)), "up": up, "fov": 0.01},
        "film": {"width": 1, "height": 1, "spp": 1, "jitter": False},
        "integrator": {"type": integrator, "max_depth": 4},
        "lights": [env],
    }


@pytest.mark.parametrize("integrator", ["path", "whitted"])
@pytest.mark.parametrize("rotate", [0.0, 90.0, -37.0])
def test_lat_long_convention(tmp_path, integrator, rotate):
    img = synthetic_map(tmp_path / "map.exr")
    env = {"type": "environment", "file": str(tmp_path / "map.exr"), "rotate": rotate, "scale": 2.0}
    for j in range(H):
        for i in range(W):
            d = texel_direction((i + 0.5) / W, (j + 0.5) / H, rotate)
            got = np.asarray(render(looking(d, env, integrator)))[0, 0]
            assert np.allclose(got, 2.0 * img[j, i], rtol=1e-6), (i, j, got, img[j, i])
    # the named directions: -z is u = 0 (texel 0 just right of the seam), +x is u = 1/4
    if rotate == 0.0:
        assert np.asarray(render(looking([0.05, 0.3, -1], env)))[0, 0, 0] == 2.0 * 1
        assert np.asarray(render(looking([1, 0.3, 0.05], env)))[0, 0, 0] == 2.0 * 3


def sky_irradiance(normals, sub=2):
    """E(n) = sum over texels of L * integral of max(0, n.w) over the texel, by sub x sub
    midpoints per texel (the renderer looks texels up by nearest, so L is constant on each)."""
    sky = lancer.read_image(REPO / "scenes" / "data" / "sky.exr", ["R", "G", "B"]).astype(np.float64)
    h, w, _ = sky.shape
    u = (np.arange(w * sub) + 0.5) / (w * sub)
    v = (np.arange(h * sub) + 0.5) / (h * sub)
    V, U = np.meshgrid(v, u, indexing="ij")
    phi, theta = 2 * math.pi * U, math.pi * V
    d = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), -np.sin(theta) * np.cos(phi)], -1)
    dw = np.sin(theta) * (2 * math.pi / (w * sub)) * (math.pi / (h * sub))
    L = np.repeat(np.repeat(sky, sub, 0), sub, 1)
    out = []
    for n in normals:
        c = np.clip(d @ n, 0, None) * dw
        out.append(np.tensordot(c, L, axes=([0, 1], [0, 1])))
    return np.array(out)


def test_diffuse_sphere_in_the_sky_matches_the_integrated_irradiance():
    res, R = 10, 0.8
    scene = {
        "lancer": 1,
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "height": 2.2},
        "film": {"width": res, "height": res, "spp": 1024, "jitter": False, "aovs": ["variance"], "seed": 0},
        "integrator": {"type": "path", "max_depth": 2},
        "lights": [{"type": "environment", "file": "data/sky.exr"}],
        "materials": {"m": {"type": "diffuse", "reflectance": R}},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
    }
    img = render(scene, spp=1024, base_dir=REPO / "scenes")
    pix = 2.2 / res
    pixels, normals = [], []
    for j in range(res):
        for i in range(res):
            x, y = (i + 0.5 - res / 2) * pix, (res / 2 - j - 0.5) * pix
            if x * x + y * y < 0.97:
                pixels.append((j, i))
                normals.append(np.array([x, y, math.sqrt(1 - x * x - y * y)]))
    expected = R / math.pi * sky_irradiance(normals)
    rendered = np.array([img[j, i] for j, i in pixels])
    sigma = np.sqrt(np.array([img.aovs["variance"][j, i] for j, i in pixels]))
    rel = rendered.mean(0) / expected.mean(0) - 1
    print(f"sky irradiance: mean rendered {rendered.mean(0)}, integrated {expected.mean(0)}, rel {rel}, "
          f"worst {np.max(np.abs(rendered - expected) / sigma):.2f} sigma")
    # the mean over the sphere within 1% and within 5 of its standard errors; every pixel
    # within 5 of its own
    sigma_mean = np.sqrt((sigma ** 2).sum(0)) / len(pixels)
    assert np.all(np.abs(rel) < 0.01)
    assert np.all(np.abs(rendered.mean(0) - expected.mean(0)) <= 5 * sigma_mean)
    assert np.all(np.abs(rendered - expected) <= 5 * sigma + 1e-4)


def ball(material, env, integrator, max_depth=16, res=15, spp=1, min_contribution=1e-5):
    return {
        "lancer": 1,
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "height": 2.2},
        "film": {"width": res, "height": res, "spp": spp, "jitter": False},
        "integrator": {"type": integrator, "max_depth": max_depth, "min_contribution": min_contribution},
        "lights": [env],
        "materials": {"m": material},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
    }


def test_mirror_ball_reflects_the_environment_under_whitted_and_path(tmp_path):
    img = synthetic_map(tmp_path / "map.exr")
    env = {"type": "environment", "file": str(tmp_path / "map.exr")}
    mirror = {"type": "conductor", "reflectance": 1}
    w = np.asarray(render(ball(mirror, env, "whitted", 4)))
    p = np.asarray(render(ball(mirror, env, "path", 4)))
    assert np.array_equal(w, p)
    res, pix, checked = 15, 2.2 / 15, 0
    for j in range(res):
        for i in range(res):
            x, y = (i + 0.5 - res / 2) * pix, (res / 2 - j - 0.5) * pix
            if x * x + y * y > 0.95:
                continue
            n = np.array([x, y, math.sqrt(1 - x * x - y * y)])
            d = np.array([0, 0, -1.0])
            r = d - 2 * (d @ n) * n
            u = (math.atan2(r[0], -r[2]) / (2 * math.pi)) % 1.0
            v = math.acos(np.clip(r[1], -1, 1)) / math.pi
            fu, fv = u * W, v * H
            if min(fu % 1, 1 - fu % 1, fv % 1, 1 - fv % 1) < 0.05:
                continue  # too close to a texel edge for float rounding
            assert np.allclose(w[j, i], img[int(fv), int(fu)], rtol=1e-5), (i, j)
            checked += 1
    assert checked > 50


def test_whitted_dielectric_and_conductor_map_to_fresnel_weights():
    env = {"type": "environment", "radiance": 1.0}
    glass = render(ball({"type": "dielectric", "ior": 1.5}, env, "whitted", max_depth=24))
    mask = glass.aovs["alpha"] > 0
    g = np.asarray(glass)[mask]
    print(f"whitted glass ball in a uniform environment: mean {g.mean():.5f}, min {g.min():.5f}")
    assert abs(g.mean() - 1) < 0.01 and g.min() > 0.97
    metal = np.asarray(render(ball({"type": "conductor", "reflectance": 0.6}, env, "whitted")))[mask]
    assert np.allclose(metal, 0.6, rtol=1e-5)
    # eta/k: the centre pixel (normal incidence) reflects ((n-1)^2 + k^2) / ((n+1)^2 + k^2)
    eta, k = [0.2, 0.9, 1.1], [3.9, 2.4, 2.2]
    gold = np.asarray(render(ball({"type": "conductor", "eta": eta, "k": k}, env, "whitted")))[7, 7]
    f0 = [((n - 1) ** 2 + kk ** 2) / ((n + 1) ** 2 + kk ** 2) for n, kk in zip(eta, k)]
    assert np.allclose(gold, f0, rtol=2e-3), (gold, f0)
