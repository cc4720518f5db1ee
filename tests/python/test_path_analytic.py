"""Analytic checks of the path integrator's direct light, and agreement with whitted.

  - A diffuse sphere lit by a point light at a known distance: each visible point has
    L = (R / pi) I cos(theta) / r^2. Nothing else is in the scene, so the BSDF-sampled
    continuation only escapes into a black background and the render is deterministic:
    checked to 1e-4 per pixel, whatever max_depth.
  - The same scene with phong (kd + ks, a highlight) renders the same image under path
    (max_depth 2) as under whitted: the two integrators share one BRDF.
  - A receiving plane under an emitting square (an object with emission, invisible to the
    camera): the irradiance at each point follows Lambert's polygon formula
    E = L/2 sum_i angle_i (n . unit(v_i x v_{i+1})). The path integrator combines light
    sampling and BSDF sampling by MIS; wrong weights (say, summing to 2 or 0.5) would miss
    by a factor, so this checks the MIS weights as well as the area pdf. Per pixel within 5
    standard errors (the variance AOV), on average within 1%.
  - An ambient light under path is a constant environment that camera rays do not see: a
    diffuse convex object renders R * I_a, the whitted ambient term, and the background
    stays black.
"""
import math

import numpy as np
import pytest

from render_helpers import TopDownOrtho, floor_quad, phong, render


def sphere_scene(material, integrator="path", max_depth=8, lights=None):
    return {
        "lancer": 1,
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "height": 2.2},
        "film": {"width": 21, "height": 21, "spp": 1, "jitter": False},
        "integrator": {"type": integrator, "max_depth": max_depth},
        "lights": lights if lights is not None else [{"type": "point", "position": LIGHT, "intensity": 30}],
        "materials": {"m": material},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
    }


LIGHT = [1.5, 2.0, 3.0]
R = 0.7


def sphere_points(res=21, height=2.2):
    pix = height / res
    for j in range(res):
        for i in range(res):
            x, y = (i + 0.5 - res / 2) * pix, (res / 2 - j - 0.5) * pix
            if x * x + y * y < 0.98:
                yield i, j, np.array([x, y, math.sqrt(1 - x * x - y * y)])


@pytest.mark.parametrize("max_depth", [2, 8])
def test_diffuse_sphere_under_a_point_light_is_analytic(max_depth):
    img = render(sphere_scene({"type": "diffuse", "reflectance": R}, max_depth=max_depth), spp=4)
    worst, lit = 0.0, 0
    light = np.array(LIGHT)
    for i, j, p in sphere_points():
        d = light - p
        r2 = d @ d
        cos = max(0.0, (d @ p) / math.sqrt(r2))
        expected = R / math.pi * 30 * cos / r2
        if expected > 1e-3:
            lit += 1
            worst = max(worst, abs(img[j, i, 0] / expected - 1))
        else:
            assert img[j, i, 0] < 1e-3
    print(f"point light on a diffuse sphere, max_depth {max_depth}: {lit} lit pixels, max relative error {worst:.2e}")
    assert lit > 100 and worst < 1e-4
    # control: the light 1% further away is detected
    far = sphere_scene({"type": "diffuse", "reflectance": R}, max_depth=max_depth,
                       lights=[{"type": "point", "position": [c * 1.01 for c in LIGHT], "intensity": 30}])
    assert np.max(np.abs(np.asarray(render(far)) - np.asarray(img))) > 1e-3


def test_path_and_whitted_share_the_brdf():
    m = phong(0.4, 0.5, shininess=30)
    a = np.asarray(render(sphere_scene(m, "path", 2)))
    b = np.asarray(render(sphere_scene(m, "whitted", 2)))
    assert a.max() > 0.2
    assert np.allclose(a, b, rtol=1e-5, atol=1e-6), np.max(np.abs(a - b))
    m = dict(m, highlight="blinn")
    a = np.asarray(render(sphere_scene(m, "path", 2)))
    b = np.asarray(render(sphere_scene(m, "whitted", 2)))
    assert np.allclose(a, b, rtol=1e-5, atol=1e-6)


def polygon_irradiance(p, n, verts, radiance):
    """Lambert's formula for the irradiance at p (normal n) from a uniform polygon."""
    v = [np.asarray(q, float) - p for q in verts]
    v = [q / np.linalg.norm(q) for q in v]
    e = 0.0
    for k in range(len(v)):
        a, b = v[k], v[(k + 1) % len(v)]
        c = np.cross(a, b)
        angle = math.acos(np.clip(a @ b, -1, 1))
        e += angle * (n @ (c / np.linalg.norm(c)))
    return abs(e) * radiance / 2


def test_area_light_with_mis_matches_lambert_polygon_formula():
    cam = TopDownOrtho(12, 12, 3.0)
    corner, eu, ev = np.array([-0.5, 1.0, -0.4]), np.array([1.0, 0, 0]), np.array([0.0, 0, 0.8])  # normal -y
    scene = {
        "lancer": 1,
        "camera": cam.camera(),
        "film": cam.film(aovs=["variance"]),
        "integrator": {"type": "path", "max_depth": 2},
        "materials": {"plane": {"type": "diffuse", "reflectance": R},
                      "lamp": {"type": "diffuse", "reflectance": 0, "emission": 4.0}},
        "objects": [floor_quad("plane", half=3),
                    {"type": "quad", "material": "lamp", "visible_to_camera": False,
                     "corner": corner.tolist(), "edge_u": eu.tolist(), "edge_v": ev.tolist()}],
    }
    img = render(scene, spp=256)
    verts = [corner, corner + eu, corner + eu + ev, corner + ev]
    rendered, expected, sigma = [], [], []
    for j in range(cam.height):
        for i in range(cam.width):
            x, z = cam.world(i, j)
            e = polygon_irradiance(np.array([x, 0.0, z]), np.array([0.0, 1, 0]), verts, 4.0)
            rendered.append(img[j, i, 0])
            expected.append(R / math.pi * e)
            sigma.append(math.sqrt(img.aovs["variance"][j, i, 0]))
    rendered, expected, sigma = map(np.array, (rendered, expected, sigma))
    print(f"area light + MIS: mean rendered {rendered.mean():.5f}, analytic {expected.mean():.5f}, "
          f"worst pixel {np.max(np.abs(rendered - expected) / sigma):.2f} sigma")
    assert abs(rendered.mean() / expected.mean() - 1) < 0.01
    assert np.all(np.abs(rendered - expected) <= 5 * sigma + 1e-5)
    # The BSDF-sampled rays do find the lamp (MIS has two strategies to weigh).
    assert img.report["rays"]["reflection"] > 0


def test_ambient_under_path_is_an_environment_hidden_from_the_camera():
    lights = [{"type": "ambient", "intensity": 0.3}]
    path = render(sphere_scene({"type": "diffuse", "reflectance": R}, "path", 8, lights), spp=256)
    whitted = render(sphere_scene({"type": "diffuse", "reflectance": R}, "whitted", 8, lights), spp=1)
    mask = path.aovs["alpha"] > 0
    assert np.all(np.asarray(path)[~mask] == 0)  # camera rays do not see it
    assert abs(np.asarray(path)[mask].mean() / (R * 0.3) - 1) < 0.01
    assert np.allclose(np.asarray(whitted)[mask], R * 0.3, rtol=1e-5)
