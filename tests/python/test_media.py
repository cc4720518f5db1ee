"""Participating media under path: closed forms, a white furnace, Beer's law in glass.

Each test has a control that the same check refuses (a 10% denser medium, a lower albedo,
Beer's law without Fresnel), so that none passes by being blind.

  slab (camera rays)    a slab of fog (null box, interior medium) in front of a uniform
                        background, max_depth 1: a camera ray counts only if it crosses
                        without scattering, so pixel = exp(-sigma_t d) in expectation (delta
                        tracking, grey and coloured); 10% denser misses it
  slab (shadow rays)    a diffuse floor lit by a directional light through the slab:
                        pixel = R/pi E exp(-sigma_t d), per pixel to 1e-5 (ratio tracking
                        with the homogeneous control is exact); 10% denser misses it
  white furnace         a sphere of albedo-1 medium (coloured sigma_s, g = 0.6) in a
                        uniform environment vanishes: image = background within noise;
                        albedo 0.9 is visibly darker
  absorbing closed form an absorbing sphere in front of a uniform background, per pixel
                        L exp(-sigma_a chord) to 1e-4; the camera inside an absorbing
                        medium; an emitting medium L_e (1 - exp(-sigma_a chord)); whitted
                        sees the sphere as vacuum
  glass + ink           a glass sphere filled with an absorbing medium, along the axis:
                        L (1-R)^2 e^-tau / (1 - R^2 e^-2tau) (Fresnel R at both interfaces,
                        the internal reflections summed); index-matched (ext_ior = ior)
                        it is Beer's law alone, exactly
"""
import math

import numpy as np
import pytest

from render_helpers import effect, render


def slab_scene(medium, max_depth=1, size=32):
    """An orthographic camera at z = 5 looking down -z through a slab 0 <= z <= 1 of the
    medium (a null box much wider than the view) at a uniform background of 1."""
    return {
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "height": 1},
        "film": {"width": size, "height": size, "aovs": []},
        "integrator": {"type": "path", "max_depth": max_depth},
        "background": 1,
        "media": {"slab": medium},
        "objects": [{"type": "box", "min": [-4, -4, 0], "max": [4, 4, 1], "material": "null", "interior": "slab"}],
    }


def denser(medium, factor=1.1):
    m = dict(medium)
    for k in ("sigma_a", "sigma_s"):
        if k in m:
            m[k] = (np.asarray(m[k], float) * factor).tolist()
    return m


def sigma_t(medium):
    return np.asarray(medium.get("sigma_a", 0), float) + np.asarray(medium.get("sigma_s", 0), float)


def mean_and_error(image):
    """Per-channel mean over pixels and its standard error (pixels are independent)."""
    px = np.asarray(image, np.float64).reshape(-1, 3)
    return px.mean(0), px.std(0, ddof=1) / math.sqrt(len(px))


GREY = {"type": "homogeneous", "sigma_a": 0.2, "sigma_s": 0.8}
COLOURED = {"type": "homogeneous", "sigma_a": 0.2, "sigma_s": [0.3, 0.8, 1.6], "phase": {"type": "hg", "g": 0.4}}


@pytest.mark.parametrize("medium", [GREY, COLOURED], ids=["grey", "coloured"])
def test_slab_transmittance_camera_rays(medium):
    expected = np.exp(-sigma_t(medium) * 1.0)
    img = render(slab_scene(medium), spp=16)
    mean, se = mean_and_error(img)
    z = np.abs(mean - expected) / se
    print(f"slab: mean {mean}, exp(-sigma_t d) {expected}, se {se}, z {z}")
    assert np.all(z < 4), (mean, expected, se)
    assert effect(img.report, "media")["runs"]
    assert img.report["rays"]["medium_scattering"] == 0  # max_depth 1: scattering ends the path
    # Control: a slab 10% denser renders outside the noise of exp(-sigma_t d).
    control, control_se = mean_and_error(render(slab_scene(denser(medium)), spp=16))
    assert np.all(np.abs(control - expected) / control_se > 4), (control, expected)
    assert np.all(np.abs(mean - np.exp(-1.1 * sigma_t(medium))) / se > 4)


def shadow_slab_scene(medium):
    """A diffuse floor (R = 0.5) at y = 0 seen from y = 0.5 straight down, lit by a
    directional light (E = 2) from +y through a slab 1 <= y <= 1.5 of the medium."""
    return {
        "camera": {"type": "orthographic", "position": [0, 0.5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "height": 1},
        "film": {"width": 16, "height": 16, "spp": 1, "jitter": False, "aovs": []},
        "integrator": {"type": "path", "max_depth": 2},
        "media": {"slab": medium},
        "lights": [{"type": "directional", "direction": [0, -1, 0], "intensity": 2}],
        "materials": {"floor": {"type": "diffuse", "reflectance": 0.5}},
        "objects": [
            {"type": "quad", "corner": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6], "material": "floor"},
            {"type": "box", "min": [-5, 1, -5], "max": [5, 1.5, 5], "material": "null", "interior": "slab"},
        ],
    }


@pytest.mark.parametrize("medium", [GREY, COLOURED], ids=["grey", "coloured"])
def test_slab_transmittance_shadow_rays(medium):
    expected = 0.5 / math.pi * 2 * np.exp(-sigma_t(medium) * 0.5)
    img = np.asarray(render(shadow_slab_scene(medium)), np.float64)
    err = np.abs(img - expected) / expected
    print(f"shadow through slab: {img[8, 8]} expected {expected}, max relative error {err.max():.2e}")
    assert err.max() < 1e-5
    control = np.asarray(render(shadow_slab_scene(denser(medium))), np.float64)
    assert np.all(np.abs(control - expected) / expected > 0.01)


def furnace_scene(medium):
    return {
        "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 32},
        "film": {"width": 16, "height": 16, "aovs": ["variance"]},
        "integrator": {"type": "path", "max_depth": 256},
        "background": 0.5,
        "media": {"cloud": medium},
        "objects": [{"type": "sphere", "radius": 1, "material": "null", "interior": "cloud"}],
    }


def test_white_furnace_medium_vanishes():
    cloud = {"type": "homogeneous", "sigma_a": 0, "sigma_s": [1, 2, 4], "phase": {"type": "hg", "g": 0.6}}
    img = render(furnace_scene(cloud), spp=256)
    px = np.asarray(img, np.float64)
    var = np.asarray(img.aovs["variance"], np.float64)
    mean, se = mean_and_error(px)
    z = np.abs(px - 0.5) / np.sqrt(np.maximum(var, 1e-12))
    print(f"furnace: mean {mean} (se {se}), worst pixel z {z.max():.2f}, "
          f"{img.report['rays']['medium_scattering']} scattering rays")
    assert np.all(np.abs(mean - 0.5) < 4 * se)
    assert np.all(np.abs(mean - 0.5) < 0.025 * 0.5)
    assert z.max() < 5
    assert img.report["rays"]["medium_scattering"] > 0
    # Control: albedo 0.9 absorbs a visible part of the light.
    grey = dict(cloud, sigma_a=[0.1 / 0.9 * s for s in (1, 2, 4)])
    control, control_se = mean_and_error(render(furnace_scene(grey), spp=64))
    print(f"furnace control (albedo 0.9): {control}")
    assert np.all(0.5 - control > 4 * control_se)


def absorbing_scene(medium, integrator="path", background=1.0, size=24):
    return {
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "height": 2.4},
        "film": {"width": size, "height": size, "spp": 1, "jitter": False, "aovs": []},
        "integrator": {"type": integrator, "max_depth": 4},
        "background": background,
        "media": {"ink": medium},
        "objects": [{"type": "sphere", "radius": 1, "material": "null", "interior": "ink"}],
    }


def chords(size=24, height=2.4):
    """The chord length through the unit sphere of each pixel's centre ray."""
    pixel = height / size
    c = (np.arange(size) + 0.5 - 0.5 * size) * pixel
    rho2 = c[None, :] ** 2 + c[:, None] ** 2
    return 2 * np.sqrt(np.maximum(0.0, 1 - rho2))


def test_absorbing_medium_closed_form():
    ink = {"type": "homogeneous", "sigma_a": [0.5, 1.0, 2.0], "sigma_s": 0}
    expected = np.exp(-chords()[..., None] * np.asarray(ink["sigma_a"]))
    img = np.asarray(render(absorbing_scene(ink)), np.float64)
    err = np.abs(img - expected).max()
    print(f"absorbing sphere: max |error| {err:.2e}, centre {img[12, 12]} vs {expected[12, 12]}")
    assert err < 1e-4
    control = np.asarray(render(absorbing_scene(denser(ink))), np.float64)
    assert np.abs(control - expected).max() > 0.01
    # Under whitted media count as vacuum: the null sphere is not there at all.
    whitted = render(absorbing_scene(ink, integrator="whitted"))
    assert np.array_equal(np.asarray(whitted), np.ones_like(img, dtype=np.float32))
    why = effect(whitted.report, "media")
    assert not why["runs"] and "vacuum" in why["why"]


def test_camera_inside_absorbing_medium():
    """camera.medium: every camera ray travels 3 units of fog to an emitting wall."""
    fog = {"type": "homogeneous", "sigma_a": [0.1, 0.2, 0.4]}
    scene = {
        "camera": {"type": "orthographic", "position": [0, 0, 3], "look_at": [0, 0, 0], "height": 1, "medium": "fog"},
        "film": {"width": 8, "height": 8, "spp": 1, "jitter": False, "aovs": []},
        "integrator": {"type": "path", "max_depth": 1},
        "media": {"fog": fog},
        "materials": {"wall": {"type": "diffuse", "reflectance": 0, "emission": 2}},
        "objects": [{"type": "quad", "corner": [-2, -2, 0], "edge_u": [4, 0, 0], "edge_v": [0, 4, 0], "material": "wall"}],
    }
    img = np.asarray(render(scene), np.float64)
    expected = 2 * np.exp(-3 * np.asarray(fog["sigma_a"]))
    assert np.abs(img - expected).max() < 1e-5 * 2
    scene["camera"].pop("medium")
    assert np.abs(np.asarray(render(scene), np.float64) - 2).max() < 1e-6  # control: no fog


def test_emitting_medium_closed_form():
    """L = Le (1 - exp(-sigma_a chord)), by the collision estimator (noisy)."""
    glow = {"type": "homogeneous", "sigma_a": 1.5, "emission": [1, 2, 3]}
    scene = absorbing_scene(glow, background=0, size=16)
    img = np.asarray(render(scene, spp=64), np.float64)
    chord = chords(16)
    inside = chord > 0.5
    expected = np.asarray(glow["emission"])[None, :] * (1 - np.exp(-1.5 * chord[inside]))[:, None]
    ratio = img[inside] / expected
    mean, se = ratio.mean(0), ratio.std(0, ddof=1) / math.sqrt(len(ratio))
    print(f"emitting medium: rendered / closed form = {mean} +- {se}")
    assert np.all(np.abs(mean - 1) < 4 * se)
    assert np.all(np.abs(mean - 1) < 0.02)
    # Control: the closed form of a 10% thinner medium is outside the noise.
    thinner = np.asarray(glow["emission"])[None, :] * (1 - np.exp(-1.35 * chord[inside]))[:, None]
    assert np.all(np.abs((img[inside] / thinner).mean(0) - 1) > 4 * se)


def glass_scene(ior, ext_ior=1.0, sigma_a=0.5):
    """One pixel, its ray along the axis of a glass sphere (radius 1) filled with an
    absorbing medium, towards an emitting square (L = 1) behind it; nothing else emits."""
    return {
        "camera": {"type": "perspective", "position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 1},
        "film": {"width": 1, "height": 1, "jitter": False, "aovs": ["variance"]},
        "integrator": {"type": "path", "max_depth": 64, "min_contribution": 0},
        "media": {"ink": {"type": "homogeneous", "sigma_a": sigma_a}},
        "materials": {"glass": {"type": "dielectric", "ior": ior, "ext_ior": ext_ior},
                      "lamp": {"type": "diffuse", "reflectance": 0, "emission": 1}},
        "objects": [
            {"type": "sphere", "radius": 1, "material": "glass", "interior": "ink"},
            {"type": "quad", "corner": [-1, -1, -3], "edge_u": [2, 0, 0], "edge_v": [0, 2, 0], "material": "lamp"},
        ],
    }


def test_glass_filled_with_ink_beer_and_fresnel():
    tau = 0.5 * 2  # sigma_a times the diameter
    r = ((1.5 - 1) / (1.5 + 1)) ** 2  # Fresnel at normal incidence, the same both ways
    expected = (1 - r) ** 2 * math.exp(-tau) / (1 - r ** 2 * math.exp(-2 * tau))
    img = render(glass_scene(1.5), spp=16384)
    value = float(np.asarray(img)[0, 0, 1])
    se = math.sqrt(float(np.asarray(img.aovs["variance"])[0, 0, 1]))
    print(f"glass + ink on the axis: {value:.5f} +- {se:.5f}, closed form {expected:.5f}, "
          f"Beer alone {math.exp(-tau):.5f}")
    assert abs(value - expected) < 4 * se
    assert abs(value - math.exp(-tau)) > 4 * se  # control: Beer's law without the interfaces
    # Index-matched (glass in a liquid of the same index): no reflection, Beer's law exactly.
    matched = float(np.asarray(render(glass_scene(1.5, ext_ior=1.5), spp=4))[0, 0, 1])
    assert abs(matched - math.exp(-tau)) < 1e-5
    # Control: the same sphere without the medium transmits (1 - R)^2 / (1 - R^2).
    clear = render(glass_scene(1.5, sigma_a=0), spp=16384)
    clear_value = float(np.asarray(clear)[0, 0, 1])
    assert abs(clear_value - (1 - r) ** 2 / (1 - r ** 2)) < 4 * math.sqrt(float(np.asarray(clear.aovs["variance"])[0, 0, 1])) + 1e-6


def test_scene_without_media_runs_no_medium_code():
    scene = absorbing_scene({"type": "homogeneous", "sigma_a": 1})
    del scene["media"]
    scene["objects"][0] = {"type": "sphere", "radius": 1}
    img = render(scene)
    e = effect(img.report, "media")
    assert not e["runs"] and e["why"] == "no medium in the scene"
    assert img.report["rays"]["medium_scattering"] == 0
    # Declared but not named by the camera or any object: not run either.
    scene["media"] = {"unused": {"type": "homogeneous", "sigma_s": 1}}
    e = effect(render(scene).report, "media")
    assert not e["runs"] and "neither the camera nor an object" in e["why"]


def test_media_render_independent_of_threads():
    """Media draw their random numbers from the same per-sample stream: bit-identical."""
    import lancer
    scene = lancer.load(furnace_scene(COLOURED))
    one = np.asarray(scene.render(spp=4, threads=1))
    two = np.asarray(scene.render(spp=4, threads=2))
    assert np.array_equal(one, two)
