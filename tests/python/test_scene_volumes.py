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

from reference_images import SceneCases, main

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "cloud": ("cloud.json", ["film.width=64", "film.height=48", "integrator.max_depth=12"], 8, 4e-3,
              # the cloud's density scale 12 -> 11: RMSE 0.157 (the paths part ways)
              ["media.cloud.scale=11"]),
    "smoke": ("smoke.json", ["film.width=48", "film.height=64"], 8, 1e-3,
              # the fire's blackbody scale 4 -> 3.6: RMSE 2.3e-3 (the same paths, dimmer fire)
              ["media.plume.blackbody_scale=3.6"]),
}
SCENES = SceneCases("volumes", CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_volume_scene_matches_reference(name):
    img = SCENES.check_reference(name)
    assert img.report["nonfinite_samples"] == 0
    assert any(p["name"] == "volumes" for p in img.report["plugins"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_volume_scene_tolerance_catches_a_small_change(name):
    SCENES.check_control(name)


def regenerate():
    SCENES.regenerate()


if __name__ == "__main__":
    main(regenerate)
