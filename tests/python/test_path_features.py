"""The path integrator's settings and outputs, on a small Cornell box.

  - max_depth counts segments as Mitsuba does: 1 shows only the emitters seen directly;
    2 is direct light, the same expectation as whitted's (whitted samples the area light,
    path combines light and BSDF samples); 3 adds one bounce of indirect light.
  - Russian roulette and min_contribution (roulette below it) terminate paths early
    without bias: the image mean stays within the noise while fewer rays are traced.
  - The variance AOV estimates the variance of each pixel's mean: it agrees with the
    spread of pixel values over independent seeds.
  - AOVs under path: albedo (reflectance; 1 for glass), normal; no NaN/Inf sample.
  - transparency is a null event: the same expectation as whitted's blend.
"""
import json
import math

import numpy as np
import pytest

from render_helpers import REPO, floor_quad, render


def cornell(res=16, spp=16, max_depth=8, integrator="path", seed=0, **integrator_keys):
    scene = json.loads((REPO / "scenes" / "cornell.json").read_text())
    scene["film"].update({"width": res, "height": res, "spp": spp, "seed": seed,
                          "aovs": ["albedo", "normal", "variance"]})
    scene["integrator"] = {"type": integrator, "max_depth": max_depth, **integrator_keys}
    return scene


def mean_and_sigma(img, row0=3):
    """The mean of rows row0.. and its standard error from the variance AOV (pixels are
    independent). The rows above hold the lamp, whose edge pixels (0 or 17 per sample)
    would dominate the error bar and make the comparisons toothless."""
    var = img.aovs["variance"][row0:]
    n = var.shape[0] * var.shape[1]
    return np.asarray(img)[row0:].reshape(-1, 3).mean(0), np.sqrt(var.reshape(-1, 3).sum(0)) / n


def test_max_depth_one_shows_only_emitters():
    img = render(cornell(max_depth=1, spp=4), spp=4)
    rgb = np.asarray(img)
    lit = rgb.max(-1) > 0
    assert 0 < lit.sum() < 10  # the lamp's few pixels (partly covered: a fraction of its radiance)
    assert np.all(rgb[lit] <= np.array([17, 12, 4]) * (1 + 1e-6))
    assert np.allclose(rgb[lit] / rgb[lit][:, :1], [1, 12 / 17, 4 / 17], rtol=1e-5)
    assert img.report["rays"]["shadow"] == 0


def test_max_depth_two_is_direct_light_as_whitted():
    path = render(cornell(max_depth=2), spp=256)
    whitted = render(cornell(max_depth=2, integrator="whitted"), spp=256)
    mp, sp = mean_and_sigma(path)
    mw, sw = mean_and_sigma(whitted)
    print(f"direct light: path {mp} +- {sp}, whitted {mw} +- {sw}")
    assert np.all(np.abs(mp - mw) < 5 * np.sqrt(sp ** 2 + sw ** 2) + 1e-4)
    assert np.all(sp < 0.005 * mp)  # the check resolves half a percent
    three = mean_and_sigma(render(cornell(max_depth=3), spp=64))[0]
    assert np.all(three > 1.15 * mp)  # one bounce of indirect light is far from negligible


def test_russian_roulette_and_min_contribution_are_unbiased():
    base = render(cornell(max_depth=32, min_contribution=0.0), spp=256)
    cut = render(cornell(max_depth=32, min_contribution=0.9, seed=1), spp=256)
    mb, sb = mean_and_sigma(base)
    mc, sc = mean_and_sigma(cut)
    print(f"min_contribution 0: {mb} +- {sb} ({base.report['rays']['total']} rays); "
          f"0.9: {mc} +- {sc} ({cut.report['rays']['total']} rays)")
    assert np.all(np.abs(mb - mc) < 5 * np.sqrt(sb ** 2 + sc ** 2))
    assert np.all(sb < 0.01 * mb)
    assert cut.report["rays"]["total"] < 0.9 * base.report["rays"]["total"]
    # the roulette from the 4th segment keeps deep paths rare: max_depth 32 costs little
    # more than max_depth 8
    eight = render(cornell(max_depth=8, min_contribution=0.0), spp=256)
    assert base.report["rays"]["total"] < 1.2 * eight.report["rays"]["total"]


def variance_ratio(sampler):
    """The spread of 8 x 8 Cornell images over 24 seeds (16 spp) against their variance AOV,
    summed over rows 3.. (without the lamp, whose few edge pixels (0 or 17 per sample)
    would dominate both sums with a handful of rare samples)."""
    scenes = [cornell(res=8, seed=s) for s in range(24)]
    for scene in scenes:
        scene["film"]["sampler"] = sampler
    imgs = [render(scene, spp=16) for scene in scenes]
    rgb = np.stack([np.asarray(i)[3:] for i in imgs])
    empirical = rgb.var(0, ddof=1)
    predicted = np.mean([i.aovs["variance"][3:] for i in imgs], axis=0)
    ratio = empirical.sum() / predicted.sum()
    print(f"variance AOV under {sampler}: empirical / predicted = {ratio:.3f}")
    return ratio


def test_variance_aov_matches_the_spread_over_seeds():
    # Independent samples: the AOV (the samples' variance over spp) is the variance of the mean.
    assert 0.8 < variance_ratio("independent") < 1.25
    # Stratified samples: the mean varies less than that, and the AOV is an upper bound.
    assert variance_ratio("zsobol") < 0.7


def test_aovs_under_path():
    scene = cornell(res=16, spp=4)
    scene["materials"]["glass"] = {"type": "dielectric", "ior": 1.5}
    scene["objects"].append({"type": "sphere", "center": [185, 250, 169], "radius": 60, "material": "glass"})
    img = render(scene, spp=4)
    albedo = img.aovs["albedo"]
    values = {tuple(float(x) for x in np.round(a.astype(np.float64), 3)) for a in albedo.reshape(-1, 3)}
    assert (0.725, 0.71, 0.68) in values and (1.0, 1.0, 1.0) in values
    n = img.aovs["normal"][img.aovs["alpha"] > 0]
    assert len(n) > 200
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-4)
    assert img.report["nonfinite_samples"] == 0


def test_transparency_is_a_null_event_with_whitted_expectation():
    def scene(integrator, max_depth):
        return {
            "lancer": 1,
            "camera": {"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "height": 2},
            "film": {"width": 8, "height": 8, "spp": 1, "jitter": False, "aovs": ["variance"]},
            "integrator": {"type": integrator, "max_depth": max_depth},
            "lights": [{"type": "point", "position": [0.3, 3, 0.2], "intensity": 10}],
            "materials": {"floor": {"type": "diffuse", "reflectance": 0.6},
                          "veil": {"type": "diffuse", "reflectance": 0.3, "transparency": 0.4}},
            "objects": [floor_quad("floor", half=2), floor_quad("veil", half=2, y=1.0)],
        }
    # whitted counts the ray through the veil as a segment; path does not (a null event).
    w = np.asarray(render(scene("whitted", 3)))
    p = render(scene("path", 2), spp=1024)
    m, s = mean_and_sigma(p, 0)
    print(f"transparency: whitted {w.reshape(-1, 3).mean(0)}, path {m} +- {s}")
    assert np.all(np.abs(m - w.reshape(-1, 3).mean(0)) < 5 * s + 1e-5)
    assert np.all(s < 0.01 * m)


def test_aovs_hold_their_own_channels_in_any_listed_order():
    ordered = cornell(res=8, spp=2)
    ordered["film"]["aovs"] = ["albedo", "normal", "depth", "variance"]
    shuffled = cornell(res=8, spp=2)
    shuffled["film"]["aovs"] = ["variance", "depth", "normal", "albedo"]
    a, b = render(ordered, spp=2), render(shuffled, spp=2)
    for name in ("albedo", "normal", "depth", "variance"):
        assert np.array_equal(a.aovs[name], b.aovs[name]), name
    assert not np.array_equal(a.aovs["depth"], a.aovs["variance"][..., 0])
