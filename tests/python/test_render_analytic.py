"""Analytic checks of direct lighting under the whitted integrator.

A diffuse plane (phong kd 0.5, ks 0) at y = 0 seen by an orthographic camera looking
straight down, film.jitter false and 1 spp, so each pixel is one ray through its centre
and hits a point we can compute exactly. The contract's light definitions then give the
pixel value in closed form:
    point:        kd/pi * I cos(theta) / r^2
    spot:         the same times cos^concentration(phi), phi the angle to the axis,
                  0 beyond the cut-off (hard edge)
    directional:  kd/pi * E cos(theta)
    ambient:      + kd * I_a
All checked to a relative error of 1e-4 (the renderer works in float32: the errors
measured are ~1e-7), and a control shows that a 1% change of intensity fails the check.
"""
import math

import numpy as np
import pytest

from render_helpers import TopDownOrtho, floor_quad, phong, point_irradiance, rel_err, render

KD = 0.5
TOL = 1e-4
# Pixels checked in the 15 x 11 image: corners, centre and some in between.
PIXELS = [(0, 0), (14, 0), (0, 10), (14, 10), (7, 5), (3, 8), (11, 2), (9, 9)]


def plane_scene(cam, lights):
    return {
        "lancer": 1,
        "camera": cam.camera(),
        "film": cam.film(),
        "background": 0,
        "integrator": {"type": "whitted", "max_depth": 4},
        "lights": lights,
        "materials": {"plane": phong(KD, 0.0)},
        "objects": [floor_quad("plane", half=10)],
    }


CAM = TopDownOrtho(15, 11, 2.2, cx=0.1, cz=-0.05)


def max_rel_error(img, cam, expected_fn, pixels=PIXELS):
    worst = 0.0
    for i, j in pixels:
        x, z = cam.world(i, j)
        expected = expected_fn(np.array([x, 0.0, z]))
        assert expected > 0
        for c in range(3):
            worst = max(worst, rel_err(img[j, i, c], expected))
    return worst


def point_expected(pos, intensity, ambient=0.0):
    return lambda p: KD / math.pi * point_irradiance(pos, intensity, p) + KD * ambient


LIGHT_POS = [0.4, 1.7, 0.3]


def test_point_light_matches_inverse_square_cosine_law():
    img = render(plane_scene(CAM, [{"type": "point", "position": LIGHT_POS, "intensity": 8}]))
    err = max_rel_error(img, CAM, point_expected(LIGHT_POS, 8))
    print(f"point light: max relative error {err:.3g}")
    assert err < TOL
    assert img.report["rays"]["camera"] == CAM.width * CAM.height
    assert img.report["rays"]["shadow"] == CAM.width * CAM.height


def test_point_light_with_ambient_adds_kd_times_ambient():
    lights = [{"type": "point", "position": LIGHT_POS, "intensity": 8}, {"type": "ambient", "intensity": 0.3}]
    img = render(plane_scene(CAM, lights))
    err = max_rel_error(img, CAM, point_expected(LIGHT_POS, 8, ambient=0.3))
    print(f"point + ambient: max relative error {err:.3g}")
    assert err < TOL
    # and the ambient term is not negligible at the check's tolerance
    assert max_rel_error(img, CAM, point_expected(LIGHT_POS, 8)) > 1e-2


def test_point_light_check_is_not_vacuous():
    """Control: the scene's intensity 1% off the one the expectation uses fails the check."""
    img = render(plane_scene(CAM, [{"type": "point", "position": LIGHT_POS, "intensity": 8 * 1.01}]))
    err = max_rel_error(img, CAM, point_expected(LIGHT_POS, 8))
    print(f"point light, intensity +1%: max relative error {err:.3g}")
    assert err > 1e-3
    # a position 1% off fails it as well
    moved = [LIGHT_POS[0], LIGHT_POS[1] * 1.01, LIGHT_POS[2]]
    img = render(plane_scene(CAM, [{"type": "point", "position": moved, "intensity": 8}]))
    assert max_rel_error(img, CAM, point_expected(LIGHT_POS, 8)) > 1e-3


@pytest.mark.parametrize("direction", [[-1.0, -2.0, -0.5], [0.3, -1.0, 0.8]])
def test_directional_light_is_kd_over_pi_times_e_cos(direction):
    e = 2.5
    img = render(plane_scene(CAM, [{"type": "directional", "direction": direction, "intensity": e}]))
    d = np.asarray(direction, float)
    cos = -d[1] / np.linalg.norm(d)
    assert 0.3 < cos < 0.95  # tilted
    err = max_rel_error(img, CAM, lambda p: KD / math.pi * e * cos)
    print(f"directional {direction}: max relative error {err:.3g}")
    assert err < TOL
    # control: the same light head-on (cos = 1) is clearly different
    assert max_rel_error(img, CAM, lambda p: KD / math.pi * e) > 1e-2


# --- spot light --------------------------------------------------------------------
# A 41 x 5 strip, 0.1 units per pixel, centred on the spot's axis: the middle row (j = 2)
# runs through the axis at x = 0.1 * (i - 20).
SPOT_CAM = TopDownOrtho(41, 5, 0.5)
SPOT_H = 2.0
SPOT_CONC = 6.0
# The hard edge at r = 1.53 on the ground: inside pixel 35 (centre r = 1.5, extent
# 1.45..1.55), 0.3 pixel from its centre and 0.2 pixel from its boundary, so the pixel
# centres nearest to the edge (1.5 lit, 1.6 dark) are far from it in angle.
SPOT_EDGE_R = 1.53
SPOT_CUTOFF = math.degrees(math.atan(SPOT_EDGE_R / SPOT_H))


def spot_scene(intensity=30.0, cutoff=SPOT_CUTOFF):
    light = {"type": "spot", "position": [0, SPOT_H, 0], "direction": [0, -1, 0], "intensity": intensity,
             "concentration": SPOT_CONC, "cutoff": cutoff}
    return plane_scene(SPOT_CAM, [light])


def spot_expected(intensity=30.0):
    pos = np.array([0, SPOT_H, 0.0])

    def f(p):
        d = p - pos
        cos_phi = SPOT_H / np.linalg.norm(d)
        if cos_phi < math.cos(math.radians(SPOT_CUTOFF)):
            return 0.0
        return KD / math.pi * point_irradiance(pos, intensity, p) * cos_phi**SPOT_CONC

    return f


def test_spot_light_cos_power_falloff():
    img = render(spot_scene())
    pixels = [(20, 2), (24, 2), (30, 2), (34, 2), (10, 2), (27, 0), (15, 4)]
    err = max_rel_error(img, SPOT_CAM, spot_expected(), pixels)
    print(f"spot falloff: max relative error {err:.3g}")
    assert err < TOL
    # the falloff is really there: the pixel 1.4 units off axis is far below plain 1/r^2
    x, z = SPOT_CAM.world(34, 2)
    plain = KD / math.pi * point_irradiance([0, SPOT_H, 0], 30.0, [x, 0, z])
    assert img[2, 34, 0] < 0.5 * plain
    # control: intensity 1% off fails the check
    img2 = render(spot_scene(intensity=30.0 * 1.01))
    assert max_rel_error(img2, SPOT_CAM, spot_expected(), pixels) > 1e-3


def test_spot_light_cutoff_edge_lands_on_predicted_pixel():
    img = render(spot_scene())
    row = img[2, :, 0]
    centre = 20
    # predicted from r = h tan(cutoff): the last pixel whose centre lies within r
    last_lit = centre + math.floor(SPOT_H * math.tan(math.radians(SPOT_CUTOFF)) / SPOT_CAM.pixel + 1e-9)
    assert last_lit == 35
    lit = np.nonzero(row > 0)[0]
    assert lit.min() == 2 * centre - last_lit  # symmetric: 5
    assert lit.max() == last_lit
    assert np.all(row[lit.min():lit.max() + 1] > 0)  # contiguous
    assert row[last_lit + 1] == 0 and row[2 * centre - last_lit - 1] == 0
    # the last lit pixel carries the cos^n value, not a blurred edge
    x, z = SPOT_CAM.world(last_lit, 2)
    assert rel_err(row[last_lit], spot_expected()(np.array([x, 0, z]))) < TOL
    # control: a cut-off one pixel wider (r = 1.63) moves the edge by exactly one pixel
    wider = math.degrees(math.atan((SPOT_EDGE_R + SPOT_CAM.pixel) / SPOT_H))
    row2 = render(spot_scene(cutoff=wider))[2, :, 0]
    assert np.nonzero(row2 > 0)[0].max() == last_lit + 1
