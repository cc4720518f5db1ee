"""scenes/textures.json (marble, wood and striped vases after the seed's Figure 3.6-4, the
last with the seed's regular pattern T(x,y,z), a bump-mapped sphere and an image-mapped
poster) against a stored reference, part by part.

The reference: tests/reference/textures_144x96.npy holds R, G, B (float32, 96 x 144 x 3)
of the scene rendered at 144 x 96 with its default 16 spp; textures_144x96.exr is the same
render written by Scene.write, for people to look at. Regenerate both, after a change
meant to alter the image, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \
        tests/python/test_scene_textures.py --regenerate

Each part is compared in its own window of the image, with its own control: a small
change of that part's texture must fall outside the tolerance in its window.
Tolerance: the same build reproduces the reference bit for bit. RMSE 2e-3 and max abs
0.15 per window leave room for other compilers and Embree versions (a sample flipped
across a silhouette or a vein changes its pixel by up to 1/16 of the local contrast).
"""

import numpy as np
import pytest

from render_helpers import REPO, effect, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

SCENE = REPO / "scenes" / "textures.json"
REFERENCE_NPY = REPO / "tests" / "reference" / "textures_144x96.npy"
REFERENCE_EXR = REPO / "tests" / "reference" / "textures_144x96.exr"
SETTINGS = ["film.width=144", "film.height=96"]
RMSE_TOL = 2e-3
MAX_ABS_TOL = 0.15

# (x0, x1, y0, y1) windows of the 144 x 96 image, each inside one part.
WINDOWS = {
    "marble vase": (26, 46, 26, 62),
    "wood vase": (98, 118, 26, 62),
    "bumpy sphere": (60, 84, 52, 72),
    "poster": (54, 90, 8, 42),
    "striped vase": (120, 129, 38, 60),
}
# A small change of each part's texture: its window must leave the tolerance.
CONTROLS = {
    "marble vase": "textures.marble.frequency=5.5",
    "wood vase": "textures.wood.rings=9.5",
    "bumpy sphere": "materials.bumpy.bump.scale=0.03",
    "poster": "textures.poster.colorspace=raw",
    "striped vase": "textures.stripes.a=3.3",
}


def window(img, part):
    x0, x1, y0, y1 = WINDOWS[part]
    return np.asarray(img)[y0:y1, x0:x1]


@pytest.fixture(scope="module")
def rendered():
    return render(SCENE, spp=None, overrides=SETTINGS)


def test_scene_uses_every_texture_feature(rendered):
    report = rendered.report
    plugins = {p["name"]: set(p["types"]) for p in report["plugins"]}
    assert plugins.get("textures") == {"marble", "wood", "regular", "fbm", "image", "checker"}, report["plugins"]
    assert effect(report, "bump_mapping")["runs"]
    assert effect(report, "ray_differentials")["runs"]
    assert effect(report, "textures")["runs"]


@pytest.mark.parametrize("part", sorted(WINDOWS))
def test_part_matches_reference(rendered, part):
    ref = load_reference(REFERENCE_NPY, (96, 144, 3))
    a, b = window(rendered, part), window(ref, part)
    e_rmse, e_max = rmse(a, b), max_abs(a, b)
    print(f"{part}: RMSE {e_rmse:.3g}, max abs {e_max:.3g}, bit-exact {np.array_equal(a, b)}")
    assert e_rmse < RMSE_TOL
    assert e_max < MAX_ABS_TOL


@pytest.mark.parametrize("part", sorted(WINDOWS))
def test_reference_tolerance_catches_a_small_change_of_the_part(part):
    ref = load_reference(REFERENCE_NPY, (96, 144, 3))
    img = render(SCENE, spp=None, overrides=SETTINGS + [CONTROLS[part]])
    a, b = window(img, part), window(ref, part)
    e_rmse = rmse(a, b)
    print(f"{part} control {CONTROLS[part]}: RMSE {e_rmse:.3g}, max abs {max_abs(a, b):.3g}")
    assert e_rmse > RMSE_TOL


def test_reference_exr_is_present():
    assert REFERENCE_EXR.exists() and REFERENCE_EXR.stat().st_size > 0


def regenerate():
    regenerate_reference(SCENE.relative_to(REPO), REFERENCE_EXR, REFERENCE_NPY, 16, SETTINGS, (96, 144, 3))


if __name__ == "__main__":
    main(regenerate)
