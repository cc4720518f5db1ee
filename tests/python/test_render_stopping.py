"""The whitted integrator's stopping rules, ray accounting and the effects that do or do
not run: each count is predicted exactly from the contract and checked beside a control
that shows the counter does move when the effect is there."""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import lancer
from render_helpers import (REPO, TopDownOrtho, build_dir, effect, floor_quad, phong, point_irradiance, rel_err,
                            render)

WHITTED = REPO / "scenes" / "whitted.json"


# --- recursion: weights and max_depth ----------------------------------------------
def mirrors_scene(kr, max_depth, min_contribution):
    """Two large mirrors facing each other (z = -1 facing +z, z = +1 facing -z) and an
    orthographic camera between them looking at the first one perpendicularly: every
    reflected ray comes straight back and hits the other mirror."""
    mirror = {"type": "phong", "kd": 0, "ks": 0, "kr": kr}
    return {
        "lancer": 1,
        "camera": {"type": "orthographic", "position": [0, 0, 0], "look_at": [0, 0, -1], "up": [0, 1, 0],
                   "height": 1},
        "film": {"width": 8, "height": 6, "spp": 1, "jitter": False},
        "background": [0.2, 0.3, 0.4],
        "integrator": {"type": "whitted", "max_depth": max_depth, "min_contribution": min_contribution},
        "materials": {"mirror": mirror},
        "objects": [
            {"type": "quad", "material": "mirror", "corner": [-5, -5, -1], "edge_u": [10, 0, 0], "edge_v": [0, 10, 0]},
            {"type": "quad", "material": "mirror", "corner": [-5, -5, 1], "edge_u": [0, 10, 0], "edge_v": [10, 0, 0]},
        ],
    }


def test_facing_mirrors_stop_on_min_contribution():
    # weights 0.5, 0.25, 0.125 pass min_contribution 0.1; 0.0625 does not: 3 reflections
    img = render(mirrors_scene(0.5, 20, 0.1), spp=2)
    rays = img.report["rays"]
    assert rays["camera"] == 8 * 6 * 2
    assert rays["reflection"] == 3 * rays["camera"]
    assert rays["shadow"] == rays["refraction"] == rays["transparency"] == 0
    # the truncated branch ends on a black mirror: no background leaks in
    assert np.all(np.asarray(img) == 0)
    # control: min_contribution 0.05 lets the fourth reflection (0.0625) through
    assert render(mirrors_scene(0.5, 20, 0.05)).report["rays"]["reflection"] == 4 * 48


@pytest.mark.parametrize("max_depth", [1, 2, 5])
def test_facing_mirrors_stop_on_max_depth(max_depth):
    # kr 0.9: the weight 0.9^k stays >= 0.1 up to k = 21, so max_depth N < 22 decides
    img = render(mirrors_scene(0.9, max_depth, 0.1))
    rays = img.report["rays"]
    assert rays["camera"] == 48
    assert rays["reflection"] == (max_depth - 1) * rays["camera"]


def test_facing_mirrors_weight_limit_at_22():
    # with max_depth 40 the weight rule stops it: 0.9^21 = 0.109 passes, 0.9^22 = 0.098 does not
    rays = render(mirrors_scene(0.9, 40, 0.1)).report["rays"]
    assert rays["reflection"] == 21 * rays["camera"]


def lit_plane_scene(max_depth, lights=None, background=0.25, plane_material=None, extra_objects=()):
    cam = TopDownOrtho(6, 4, 4.0)
    return cam, {
        "lancer": 1,
        "camera": cam.camera(),
        "film": cam.film(),
        "background": background,
        "integrator": {"type": "whitted", "max_depth": max_depth},
        "lights": lights if lights is not None else [{"type": "point", "position": [0.3, 2, 0.2], "intensity": 10}],
        "materials": {"plane": plane_material or phong(0.5, 0.0)},
        # the plane covers the left half of the view (x < 0): the rest is background
        "objects": [{"type": "quad", "material": "plane", "corner": [-3, 0, 3], "edge_u": [3, 0, 0],
                     "edge_v": [0, 0, -6]}, *extra_objects],
    }


def test_max_depth_1_shows_emitters_and_background_only():
    cam, scene = lit_plane_scene(1)
    img = render(scene)
    left, right = np.asarray(img)[:, :3], np.asarray(img)[:, 3:]
    assert np.all(left == 0)  # a lit diffuse plane shows only its emission, 0
    assert np.all(right == np.float32(0.25))
    assert img.report["rays"]["shadow"] == 0
    assert effect(img.report, "direct_lighting")["runs"] is False
    # an emitting surface is still seen at max_depth 1
    _, scene = lit_plane_scene(1, plane_material=phong(0.5, 0.0, emission=0.7))
    assert np.allclose(np.asarray(render(scene))[:, :3], 0.7, rtol=0, atol=1e-7)
    # control: max_depth 2 adds direct light
    _, scene = lit_plane_scene(2)
    img2 = render(scene)
    assert np.all(np.asarray(img2)[:, :3] > 0.01)
    assert img2.report["rays"]["shadow"] == 12
    assert effect(img2.report, "direct_lighting")["runs"] is True


# --- refraction ----------------------------------------------------------------------
SMALL = ["film.width=32", "film.height=24", "film.spp=1"]


def test_zero_kt_traces_no_refraction_rays():
    img = render(WHITTED, overrides=SMALL + ["materials.glass.kt=0", "materials.glass.kr=0.9"])
    assert img.report["rays"]["refraction"] == 0
    e = effect(img.report, "refraction")
    assert e["runs"] is False
    assert "kt" in e["why"]
    assert img.report["rays"]["reflection"] > 0


def test_whitted_scene_traces_refraction_rays():
    img = render(WHITTED, overrides=SMALL)
    assert img.report["rays"]["refraction"] > 0
    e = effect(img.report, "refraction")
    assert e["runs"] is True
    assert "glass" in e["why"]


# --- shadow rays -----------------------------------------------------------------------
def test_light_without_shadows_traces_no_shadow_rays():
    light = {"type": "point", "position": [0.3, 2, 0.2], "intensity": 10, "shadows": False}
    _, scene = lit_plane_scene(4, lights=[light])
    img = render(scene)
    assert img.report["rays"]["shadow"] == 0
    e = effect(img.report, "shadow_rays lights[0]")
    assert e["runs"] is False and "shadows: false" in e["why"]
    assert np.all(np.asarray(img)[:, :3] > 0.01)  # still lit, just unshadowed


def test_light_with_shadows_traces_shadow_rays():
    light = {"type": "point", "position": [0.3, 2, 0.2], "intensity": 10, "shadows": True}
    _, scene = lit_plane_scene(4, lights=[light])
    img = render(scene)
    assert img.report["rays"]["shadow"] == 12  # one per plane pixel
    assert effect(img.report, "shadow_rays lights[0]")["runs"] is True


def test_ambient_only_scene_traces_no_shadow_rays():
    _, scene = lit_plane_scene(4, lights=[{"type": "ambient", "intensity": 0.4}])
    img = render(scene)
    assert img.report["rays"]["shadow"] == 0
    assert np.allclose(np.asarray(img)[:, :3], 0.5 * 0.4, rtol=1e-6, atol=0)


# --- plugins in the report -------------------------------------------------------------
def test_scene_without_plugin_types_lists_no_plugins():
    _, scene = lit_plane_scene(2)
    assert lancer.load(scene).info()["plugins"] == []
    assert render(scene).report["plugins"] == []


def test_whitted_scene_lists_the_textures_plugin():
    info = lancer.load(WHITTED).info()
    assert info["plugins"] == [{"name": "textures", "types": ["checker"]}]
    assert effect(info, "textures")["runs"] is True


# The test plugin is found only through LANCER_PLUGIN_PATH, which the loader reads once
# per process: each case runs in its own interpreter.
PLUGIN_CHILD = r"""
import json, sys
import lancer
scene = json.loads(sys.argv[1])
try:
    img = lancer.load(scene).render(spp=1, threads=1)
except lancer.LancerError as e:
    print(json.dumps({"error": str(e)}))
    sys.exit(0)
out = {"report": img.report, "albedo": img.aovs["albedo"].tolist()}
print(json.dumps(out))
"""

GRAD_CAM = TopDownOrtho(8, 8, 2.0)


def gradient_scene(texture_type):
    return {
        "lancer": 1,
        "camera": GRAD_CAM.camera(),
        "film": GRAD_CAM.film(aovs=["albedo"]),
        "textures": {"g": {"type": texture_type}},
        "lights": [{"type": "ambient", "intensity": 1}],
        "materials": {"grad": {"type": "phong", "kd": {"texture": "g"}}},
        # u along +x from x = -1, v along -z from z = 1: u = (x + 1) / 2, v = (1 - z) / 2
        "objects": [{"type": "quad", "material": "grad", "corner": [-1, 0, 1], "edge_u": [2, 0, 0],
                     "edge_v": [0, 0, -2]}],
    }


def run_plugin_child(scene, plugin_path):
    python_path = os.pathsep.join(filter(None, [str(build_dir() / "python"), os.environ.get("PYTHONPATH")]))
    env = dict(os.environ, LANCER_PLUGIN_PATH=str(plugin_path), PYTHONPATH=python_path)
    proc = subprocess.run([sys.executable, "-c", PLUGIN_CHILD, json.dumps(scene)], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_test_plugin_texture_renders():
    out = run_plugin_child(gradient_scene("test_gradient"), build_dir() / "tests" / "plugins")
    assert "error" not in out, out["error"]
    report = out["report"]
    assert report["nonfinite_samples"] == 0
    assert {"name": "lancer_test_plugin", "types": ["test_gradient"]} in report["plugins"]
    albedo = np.asarray(out["albedo"])
    for i, j in [(1, 6), (6, 2), (0, 0), (7, 7)]:
        x, z = GRAD_CAM.world(i, j)
        expected = [(x + 1) / 2, (1 - z) / 2, 0.0]
        assert np.allclose(albedo[j, i], expected, atol=1e-5), (i, j, albedo[j, i], expected)
    assert albedo[6, 1, 0] < albedo[2, 6, 0] and albedo[6, 1, 1] < albedo[2, 6, 1]


def test_plugin_with_wrong_abi_is_refused():
    out = run_plugin_child(gradient_scene("test_bad_abi"), build_dir() / "tests" / "plugins_bad_abi")
    assert "error" in out
    assert "was built for plugin ABI 1004, this lancer has ABI 4" in out["error"]
    assert "lancer_test_plugin_bad_abi" in out["error"]


def test_plugin_with_missing_library_is_refused(tmp_path):
    shutil.copy(build_dir() / "tests" / "plugins" / "lancer_test_plugin.types", tmp_path)
    out = run_plugin_child(gradient_scene("test_gradient"), tmp_path)
    assert "error" in out
    assert "library missing" in out["error"]
    assert str(tmp_path / "lancer_test_plugin.so") in out["error"]


def test_unknown_texture_without_plugin_path_is_refused():
    # control for the three above: without the plugin folder the type is unknown
    with pytest.raises(lancer.LancerError, match="unknown texture type 'test_gradient'"):
        lancer.load(gradient_scene("test_gradient"))


# --- transparency ----------------------------------------------------------------------
TCAM = TopDownOrtho(5, 5, 1.0)
TLIGHT = [0.2, 3.0, 0.1]


def transparency_scene(veil=True, emitter=True, veil_visible=True, veil_y=1.0, t=0.5):
    objects = []
    if emitter:  # faces +y, towards the camera; kd 0 so that only its emission shows
        objects.append(floor_quad("glow", half=3))
    else:
        objects.append(floor_quad("plane", half=3))
    if veil:
        objects.append(floor_quad("veil", half=3, y=veil_y, visible_to_camera=veil_visible))
    return {
        "lancer": 1,
        "camera": TCAM.camera(),
        "film": TCAM.film(),
        "integrator": {"type": "whitted", "max_depth": 4},
        "lights": [{"type": "point", "position": TLIGHT, "intensity": 5}],
        "materials": {"glow": phong(0.0, 0.0, emission=0.8), "plane": phong(0.5, 0.0),
                      "veil": phong(0.5, 0.0, transparency=t)},
        "objects": objects,
    }


def test_transparent_surface_blends_with_what_is_behind():
    img = render(transparency_scene())
    worst = 0.0
    for i, j in [(0, 0), (2, 2), (4, 1), (3, 4)]:
        x, z = TCAM.world(i, j)
        surface = 0.5 / math.pi * point_irradiance(TLIGHT, 5, [x, 1.0, z])
        expected = 0.5 * 0.8 + 0.5 * surface
        worst = max(worst, rel_err(img[j, i, 0], expected))
    print(f"transparency blend: max relative error {worst:.3g}")
    assert worst < 1e-5
    rays = img.report["rays"]
    assert rays["transparency"] == rays["camera"] == 25
    assert effect(img.report, "transparency")["runs"] is True


def test_shadow_rays_through_transparent_surface_are_attenuated_by_t():
    # the veil is hidden from the camera but casts a shadow: the plane gets half the light
    img = render(transparency_scene(emitter=False, veil_visible=False, veil_y=1.5))
    open_img = render(transparency_scene(emitter=False, veil=False))
    ratio = np.asarray(img)[..., 0] / np.asarray(open_img)[..., 0]
    print(f"shadow attenuation ratio: {ratio.min():.9f} .. {ratio.max():.9f}")
    assert np.allclose(ratio, 0.5, rtol=1e-6, atol=0)
    x, z = TCAM.world(1, 3)
    assert rel_err(open_img[3, 1, 0], 0.5 / math.pi * point_irradiance(TLIGHT, 5, [x, 0, z])) < 1e-5
    assert img.report["rays"]["transparency"] == 0  # camera rays never meet the veil
    assert effect(img.report, "transparent_shadows")["runs"] is True
    # control: an opaque veil (transparency 0) casts a full shadow
    dark = render(transparency_scene(emitter=False, veil_visible=False, veil_y=1.5, t=0.0))
    assert np.all(np.asarray(dark) == 0)


def test_no_transparency_rays_without_transparency():
    img = render(transparency_scene(veil=False))
    assert img.report["rays"]["transparency"] == 0
    assert effect(img.report, "transparency")["runs"] is False
    assert np.allclose(np.asarray(img), 0.8, rtol=1e-6)  # just the emitter


# --- area light ------------------------------------------------------------------------
AREA_H = 1.0
AREA_A, AREA_B = 0.5, 0.3  # the light's extent along x and z
AREA_L = 4.0
AREA_KD = 0.5


def corner_form_factor(a, b, h):
    """Form factor from a differential area to a parallel rectangle a x b at height h,
    with the rectangle's corner straight above it; odd in a and in b, so that signed
    sums give any rectangle."""
    x, y = a / h, b / h
    sx, sy = math.sqrt(1 + x * x), math.sqrt(1 + y * y)
    return (x / sx * math.atan(y / sx) + y / sy * math.atan(x / sy)) / (2 * math.pi)


def rectangle_form_factor(px, pz, x0, x1, z0, z1, h):
    f = corner_form_factor
    return (f(x1 - px, z1 - pz, h) - f(x0 - px, z1 - pz, h) - f(x1 - px, z0 - pz, h) + f(x0 - px, z0 - pz, h))


def area_scene(cam, samples, occluder=None):
    light = {"type": "area", "samples": samples, "radiance": AREA_L,
             # edge_u x edge_v = -y: it emits downwards
             "shape": {"type": "quad", "corner": [-AREA_A / 2, AREA_H, -AREA_B / 2], "edge_u": [AREA_A, 0, 0],
                       "edge_v": [0, 0, AREA_B]}}
    objects = [floor_quad("plane", half=3)]
    if occluder:
        objects.append(occluder)
    return {
        "lancer": 1,
        "camera": cam.camera(),
        "film": cam.film(),
        "integrator": {"type": "whitted", "max_depth": 2},
        "lights": [light],
        "materials": {"plane": phong(AREA_KD, 0.0), "block": phong(0.5, 0.0)},
        "objects": objects,
    }


def test_area_light_matches_rectangle_form_factor():
    # camera between the light and the plane (rays start at y = 0.5 and go down)
    cam = TopDownOrtho(5, 5, 1.0, y=0.5)
    img = render(area_scene(cam, samples=64), spp=256)
    worst = 0.0
    for j in range(5):
        for i in range(5):
            x, z = cam.world(i, j)
            # radiance L over form factor F: irradiance pi L F, pixel kd/pi * that
            expected = AREA_KD * AREA_L * rectangle_form_factor(x, z, -AREA_A / 2, AREA_A / 2, -AREA_B / 2,
                                                                 AREA_B / 2, AREA_H)
            worst = max(worst, rel_err(img[j, i, 0], expected))
    centre = AREA_KD * AREA_L * 4 * corner_form_factor(AREA_A / 2, AREA_B / 2, AREA_H)
    print(f"area light: centre {img[2, 2, 0]:.6f} expected {centre:.6f}; max relative error {worst:.3g}")
    assert rel_err(img[2, 2, 0], centre) < 0.01
    assert worst < 0.01
    assert img.report["rays"]["shadow"] == 25 * 256 * 64
    # the tiny-light approximation L A cos^2 / r^2 is 10% off at this size: the check resolves that
    approx = AREA_KD / math.pi * AREA_L * AREA_A * AREA_B / AREA_H**2
    assert rel_err(centre, approx) > 0.03


def test_area_light_casts_a_penumbra():
    # a slab over x >= 0 between the light and the plane, the camera under it
    cam = TopDownOrtho(41, 3, 0.15, y=0.2)  # 0.05 units per pixel, x from -1 to 1
    slab = {"type": "box", "material": "block", "min": [0, 0.4, -2], "max": [2, 0.45, 2]}
    img = render(area_scene(cam, samples=16, occluder=slab), spp=16)
    row = np.asarray(img)[1, :, 0]
    x = np.array([cam.world(i, 1)[0] for i in range(41)])
    full = np.array([AREA_KD * AREA_L * rectangle_form_factor(xi, 0, -AREA_A / 2, AREA_A / 2, -AREA_B / 2, AREA_B / 2,
                                                              AREA_H) for xi in x])
    # fully lit for x < -0.205 (no ray to the light reaches the slab), fully dark for
    # x > 0.167 (every ray to the light meets it)
    lit, dark = x < -0.21, x > 0.17
    assert np.all(np.abs(row[lit] / full[lit] - 1) < 0.05)
    assert np.all(row[dark] == 0)
    frac = row / full
    between = (frac > 0.05) & (frac < 0.95)
    print(f"penumbra: {between.sum()} pixels between 5% and 95% of full light")
    assert between.sum() >= 4
    assert np.all(np.diff(frac[~lit & ~dark]) < 0.1)  # falls off across the penumbra, noise aside
