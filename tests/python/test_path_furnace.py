"""White furnace tests of the path integrator.

A convex object inside a uniform environment of radiance L sees only the environment, so
an energy-conserving, non-absorbing surface must render as L exactly, whatever its BSDF
(a lossless surface returns what it receives):
  - diffuse, reflectance 1: L within 1% at 1024 spp (measured: ~1e-4), and every pixel
    within 5 standard errors (the film's variance AOV gives them);
  - dielectric (ior 1.5, no absorption): L as well, through up to 64 segments of TIR;
  - a rough conductor with Fresnel 1 (reflectance 1): its single-scattering microfacet
    BRDF loses the energy that would have scattered more than once between microfacets,
    so each pixel renders L E(mu), the directional albedo at its view angle, computed here
    by quadrature of an independent numpy implementation of GGX with separable Smith
    masking. The loss 1 - E(mu) (mu = 1, 0.7, 0.4, 0.1) is 1%, 2%, 4%, 13% for alpha 0.1;
    12%, 16%, 19%, 16% for alpha 0.3; 31%, 32%, 30%, 23% for alpha 0.5 and 69%, 64%, 56%,
    44% for alpha 1 (at alpha 1, D is uniform and half of the microfacet normals reflect
    below the horizon at normal incidence). The test checks the render against L E(mu)
    within 1% on the mean and 5 standard errors per pixel, and that the loss is really
    there (L itself is off by far more than the tolerance).
The images are tiny (16 x 16, orthographic, one ray through each pixel centre) so that the
1024-spp renders take well under a second.
"""
import math

import numpy as np
import pytest

from render_helpers import render

RES = 16


def furnace(material, radiance=1.0, spp=1024, max_depth=64, jitter=False):
    return {
        "lancer": 1,
        "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0],
                   "height": 2.2},
        "film": {"width": RES, "height": RES, "spp": spp, "jitter": jitter, "aovs": ["normal", "variance"]},
        "integrator": {"type": "path", "max_depth": max_depth},
        "lights": [{"type": "environment", "radiance": radiance}],
        "materials": {"m": material},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
    }


def sphere_mask(img):
    return img.aovs["alpha"] > 0


@pytest.mark.parametrize("radiance", [1.0, [0.5, 1.0, 2.0]])
def test_white_diffuse_sphere_vanishes_in_the_furnace(radiance):
    img = render(furnace({"type": "diffuse", "reflectance": 1}, radiance), spp=1024)
    mask = sphere_mask(img)
    assert mask.sum() > 100
    expected = np.broadcast_to(np.asarray(radiance, float), (3,))
    rgb = np.asarray(img)
    mean = rgb[mask].mean(0)
    rel = np.abs(mean / expected - 1)
    print(f"furnace diffuse: sphere mean {mean}, relative error {rel.max():.2e}")
    assert rel.max() < 0.01
    # every pixel within 5 standard errors (the variance AOV) and within 3% of L
    sigma = np.sqrt(img.aovs["variance"][mask])
    assert np.all(np.abs(rgb[mask] - expected) <= 5 * sigma + 1e-6)
    assert np.all(np.abs(rgb[mask] / expected - 1) < 0.03)
    # the environment seen directly is L exactly
    assert np.allclose(rgb[~mask], expected, rtol=1e-6)


def test_furnace_control_grey_sphere_is_visible():
    """Control: reflectance 0.9 renders 0.9 L, far outside the 1% tolerance."""
    img = render(furnace({"type": "diffuse", "reflectance": 0.9}), spp=256)
    mean = np.asarray(img)[sphere_mask(img)].mean()
    assert abs(mean - 0.9) < 0.01


def test_dielectric_sphere_vanishes_in_the_furnace():
    img = render(furnace({"type": "dielectric", "ior": 1.5}), spp=1024)
    mask = sphere_mask(img)
    mean = np.asarray(img)[mask].mean(0)
    print(f"furnace dielectric: sphere mean {mean}")
    assert np.all(np.abs(mean - 1) < 0.01)


# --- GGX directional albedo, written independently of the C++ code ---------------------
def ggx_d(cos_h, a):
    c2 = cos_h * cos_h
    return a * a / (math.pi * (c2 * (a * a - 1) + 1) ** 2)


def ggx_g1(cos_w, a):
    c2 = np.clip(cos_w * cos_w, 1e-12, 1)
    tan2 = (1 - c2) / c2
    return 2 / (1 + np.sqrt(1 + a * a * tan2))


def directional_albedo(mu, a, n_theta=400, n_phi=400):
    """E(mu) = integral over half vectors h of D(h) G1(o) G1(i) (o.h) / cos_o, i = reflect(o, h),
    by the midpoint rule in (theta_h, phi_h) (F = 1)."""
    th = (np.arange(n_theta) + 0.5) / n_theta * (math.pi / 2)
    ph = (np.arange(n_phi) + 0.5) / n_phi * (2 * math.pi)
    T, P = np.meshgrid(th, ph, indexing="ij")
    h = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    o = np.array([math.sqrt(max(0.0, 1 - mu * mu)), 0.0, mu])
    oh = h @ o
    i = 2 * oh[..., None] * h - o
    valid = (oh > 0) & (i[..., 2] > 0)
    integrand = ggx_d(h[..., 2], a) * ggx_g1(mu, a) * ggx_g1(i[..., 2], a) * oh / mu
    dw = np.sin(T) * (math.pi / 2 / n_theta) * (2 * math.pi / n_phi)
    return float(np.sum(np.where(valid, integrand, 0.0) * dw))


@pytest.mark.parametrize("alpha", [0.3, 1.0])
def test_rough_conductor_furnace_loses_the_single_scattering_energy(alpha):
    img = render(furnace({"type": "conductor", "reflectance": 1, "roughness": alpha}), spp=1024)
    mask = sphere_mask(img)
    rgb = np.asarray(img)[..., 0]
    # The pixel centres' view angles (orthographic along -z: mu = n_z).
    pix = 2.2 / RES
    sigma_img = np.sqrt(img.aovs["variance"][..., 0])
    rendered, expected, sigma = [], [], []
    cache = {}
    for j in range(RES):
        for i in range(RES):
            if not mask[j, i]:
                continue
            x, y = (i + 0.5 - RES / 2) * pix, (RES / 2 - j - 0.5) * pix
            mu = math.sqrt(max(1e-6, 1 - x * x - y * y))
            key = round(mu, 6)
            if key not in cache:
                cache[key] = directional_albedo(mu, alpha)
            rendered.append(rgb[j, i])
            expected.append(cache[key])
            sigma.append(sigma_img[j, i])
    rendered, expected, sigma = np.array(rendered), np.array(expected), np.array(sigma)
    loss = 1 - expected
    e0, e_grazing = directional_albedo(1.0, alpha), directional_albedo(0.1, alpha)
    print(f"alpha {alpha}: E(1) {e0:.4f} (loss {1 - e0:.2%}), E(0.1) {e_grazing:.4f} (loss {1 - e_grazing:.2%}); "
          f"sphere: rendered mean {rendered.mean():.4f}, expected {expected.mean():.4f}, "
          f"max pixel deviation {np.max(np.abs(rendered / expected - 1)):.3%}")
    assert abs(rendered.mean() / expected.mean() - 1) < 0.01
    assert np.all(np.abs(rendered - expected) <= 5 * sigma + 1e-4)
    # The loss is real: the furnace's L is off by far more than the tolerance.
    assert loss.mean() > 0.1
    assert 1 - rendered.mean() > 0.1
    # at alpha 1 the loss at normal incidence exceeds one half (uniform D, see above)
    if alpha == 1.0:
        assert 1 - e0 > 0.5
