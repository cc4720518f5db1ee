"""scenes/cloud.json (a noise cloud from a procedural .vdb, path traced with delta tracking
against its majorant grid) and scenes/smoke.json (a smoke plume with blackbody fire at its
base, from density and temperature grids) against stored reference images, at small sizes.

The references: tests/reference/volumes_*.exr are the CLI's renders (kept for people to
look at); the .npy files hold their R, G, B as float32, which the tests read. Regenerate
them, after a change meant to alter the images, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \\
        tests/python/test_scene_volumes.py --regenerate

Tolerance. The same build reproduces each render bit for bit; the tolerances are room for
other compilers and CPUs (a path that scatters a float ulp elsewhere parts from the
reference's, and at 8 spp one such path is visible). Each scene has a control, a small
change of one parameter that must fall outside the tolerance (measured figures in the
comments).
"""
import pytest

from render_helpers import REPO, render
from reference_images import load_reference, main, max_abs, regenerate_reference, rmse

REFERENCES = REPO / "tests" / "reference"

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "cloud": ("cloud.json", ["film.width=64", "film.height=48", "integrator.max_depth=12"], 8, 4e-3,
              # the cloud's density scale 12 -> 11: RMSE 0.139 (the paths part ways)
              ["media.cloud.scale=11"]),
    "smoke": ("smoke.json", ["film.width=48", "film.height=64"], 8, 1e-3,
              # the fire's blackbody scale 4 -> 3.6: RMSE 2.3e-3 (the same paths, dimmer fire)
              ["media.plume.blackbody_scale=3.6"]),
}


def paths(name):
    scene, settings, spp, _, _ = CASES[name]
    w = next(s for s in settings if s.startswith("film.width=")).split("=")[1]
    h = next(s for s in settings if s.startswith("film.height=")).split("=")[1]
    stem = f"volumes_{name}_{w}x{h}"
    return REPO / "scenes" / scene, REFERENCES / f"{stem}.exr", REFERENCES / f"{stem}.npy", (int(h), int(w), 3)


def render_case(name, extra=()):
    scene, settings, spp, _, _ = CASES[name]
    return render(paths(name)[0], spp=spp, overrides=settings + list(extra))


@pytest.mark.parametrize("name", sorted(CASES))
def test_volume_scene_matches_reference(name):
    _, _, npy, shape = paths(name)
    ref = load_reference(npy, shape)
    img = render_case(name)
    e_rmse, e_max = rmse(img, ref), max_abs(img, ref)
    print(f"{name} reference: RMSE {e_rmse:.3g}, max abs {e_max:.3g}")
    assert e_rmse < CASES[name][3]
    assert img.report["nonfinite_samples"] == 0
    assert any(p["name"] == "volumes" for p in img.report["plugins"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_volume_scene_tolerance_catches_a_small_change(name):
    _, _, npy, shape = paths(name)
    ref = load_reference(npy, shape)
    img = render_case(name, CASES[name][4])
    e_rmse = rmse(img, ref)
    print(f"{name} control {CASES[name][4]}: RMSE {e_rmse:.3g}")
    assert e_rmse > CASES[name][3]


def regenerate():
    for name, (scene, settings, spp, _, _) in CASES.items():
        path, exr, npy, shape = paths(name)
        regenerate_reference(path.relative_to(REPO), exr, npy, spp, settings, shape)


if __name__ == "__main__":
    main(regenerate)
