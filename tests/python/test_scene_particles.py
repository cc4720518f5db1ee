"""Reeves particle systems (plugin volumes, medium `particles`, docs/particles.md):
scenes/fire.json (a burning house: particles drawn as points after the tiles, with the
depth test against the house) and scenes/fireworks.json (bursts and a fountain drawn as
streaks during camera.shutter) against stored reference images, plus the frame, the
report and bad input.

The references: tests/reference/particles_*.exr are the CLI's renders; the .npy files
hold their R, G, B as float32, which the tests read. Regenerate them, after a change meant
to alter the images, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \\
        tests/python/test_scene_particles.py --regenerate

Tolerance. The simulation is deterministic for its seed (a counter-based generator) and the
same build reproduces each render bit for bit; the RMSE tolerances are room for other
compilers and libm (sin, cos and cbrt place the particles to an ulp or so). Each scene has
a control, a small change of one parameter that must fall outside the tolerance (measured
figures in CASES' comments).
"""
import json
import subprocess

import numpy as np
import pytest

from render_helpers import REPO, build_dir, effect, render
from reference_images import SceneCases, main

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "fire": ("fire.json", ["film.width=80", "film.height=60"], 2, 2e-3,
             # 1% more births on the roof (2020 a frame): RMSE 0.028
             ["media.roof_fire.birth.mean=2020"]),
    "fireworks": ("fireworks.json", ["film.width=96", "film.height=72"], 1, 2e-3,
                  # the shutter open 0.8 frames instead of 1 (shorter streaks): RMSE 4.3e-3
                  ["camera.shutter=[-0.8, 0]"]),
}
SCENES = SceneCases("particles", CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_particle_scene_matches_reference(name):
    img = SCENES.check_reference(name)
    assert any(p["name"] == "volumes" and "particles" in p["types"] for p in img.report["plugins"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_particle_scene_tolerance_catches_a_small_change(name):
    SCENES.check_control(name)


def small_fire(**extra):
    scene = json.loads((REPO / "scenes" / "fire.json").read_text())
    scene["film"].update({"width": 48, "height": 36, "spp": 1})
    scene.update(extra)
    return scene


def test_any_frame_renders_and_a_frame_is_its_own():
    # Frame 40 from the scene, from --frame and twice: the same image; another frame differs.
    a = np.asarray(render(small_fire()))
    b = np.asarray(render(small_fire(), overrides=["frame=40"]))
    c = np.asarray(render(small_fire(frame=41)))
    far = np.asarray(render(small_fire(frame=5000)))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.isfinite(far).all() and far.max() > 0
    # Frame 0 holds only its own births: less fire than frame 40, where births and deaths balance.
    first = np.asarray(render(small_fire(frame=0)))
    assert 0 < first.sum() < 0.5 * a.sum()


def test_the_report_lists_the_image_passes():
    img = render(small_fire())
    stages = {p["name"]: p.get("stage") for p in img.report["passes"]}
    assert stages == {"media.roof_fire": "after_image", "media.window_fire": "after_image"}
    assert effect(img.report, "image_pass media.roof_fire")["runs"]
    assert "image_passes" in img.report["phases_seconds"]


def test_particles_behind_the_house_are_hidden():
    # The roof fire from behind the house, low: the house hides its lower half. Without the
    # house, more of the fire's light reaches the image.
    scene = small_fire(camera={"type": "perspective", "position": [0, 0.8, -6], "look_at": [0, 1.6, 0], "fov": 40})
    del scene["media"]["window_fire"]
    with_house = np.asarray(render(scene)).sum()
    scene["objects"] = [o for o in scene["objects"] if o["name"] not in ("house", "roof", "window", "door")]
    without = np.asarray(render(scene)).sum()
    assert with_house < 0.9 * without


def grid_fire(rendering=True):
    """The roof fire rasterized into grids, a medium inside a null box, under path."""
    scene = small_fire(integrator={"type": "path", "max_depth": 4})
    scene["film"]["spp"] = 4
    del scene["media"]["window_fire"]
    fire = scene["media"]["roof_fire"]
    fire.update({"rendering": "grid", "voxel_size": 0.06, "scale": 1, "sigma_a": 1, "sigma_s": 0.2,
                 "emission": [3, 1.2, 0.3]})
    if rendering:
        scene["objects"].append({"type": "box", "name": "fire volume", "material": "null", "interior": "roof_fire",
                                 "min": [-1.6, 1.7, -1.0], "max": [2.2, 3.8, 1.0]})
    return scene


def test_grid_rendering_is_a_medium_among_surfaces():
    with_fire = render(grid_fire())
    without = render(grid_fire(rendering=False))  # declared, named by no object: vacuum
    assert effect(with_fire.report, "media")["runs"] and not effect(without.report, "media")["runs"]
    a, b = np.asarray(with_fire), np.asarray(without)
    assert np.isfinite(a).all()
    # The fire glows above the roof (the image's upper middle), and the house still shows.
    assert a[:18, 12:36].sum() > 2 * b[:18, 12:36].sum()
    assert with_fire.report["passes"] == [] or all(p.get("stage") != "after_image" for p in with_fire.report["passes"])


def test_bad_input_is_one_line_with_file_and_path(tmp_path):
    scene = small_fire()
    scene["media"]["roof_fire"]["emitter"]["shape"] = "cube"
    path = tmp_path / "bad_fire.json"
    path.write_text(json.dumps(scene))
    out = tmp_path / "out.exr"
    run = subprocess.run([str(build_dir() / "bin" / "lancer"), "render", str(path), "-o", str(out)],
                         capture_output=True, text=True)
    assert run.returncode != 0 and not out.exists()
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, run.stderr
    assert "bad_fire.json: media.roof_fire.emitter.shape: " in lines[0]


def regenerate():
    SCENES.regenerate()


if __name__ == "__main__":
    main(regenerate)
