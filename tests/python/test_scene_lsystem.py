"""Plants (plugin lsystem): scenes/tree.json (ABOP Figure 1.25, the seed's Figure 3.7-5),
scenes/forest.json (1,000 instances of three plants) and scenes/growth.json (a timed
tDOL-system at a frame) against stored references; instancing against the flat plant; the
frame reaching the growth; the report's figures.

The references: tests/reference/lsystem_*.exr are the CLI's renders; the .npy files hold
their R, G, B. Regenerate them, after a change meant to alter the images, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \\
        tests/python/test_scene_lsystem.py --regenerate

Derivations and turtle are deterministic (stochastic draws are hashes of the seed), so the
same build reproduces each image bit for bit; the tolerances are room for other compilers
and CPUs, at least four times the difference that rounding alone makes, measured as the same plants
with more of their branches placed as parts (instance_min_primitives=1), whose rays then run
in other coordinates: RMSE 4.1e-4 for the tree (flat against instanced), 4.7e-4 for the
forest, 4e-9 for the growth. Each scene has a control, a small change of one parameter that
must fall outside the tolerance (the figures in comments).
"""
import numpy as np
import pytest

from reference_images import SceneCases, main
from render_helpers import REPO, render

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "tree": ("tree.json", ["film.width=80", "film.height=80"], 4, 2e-3,
             # the branching angle 22.5 -> 24 degrees: RMSE 0.12
             ["objects[1].angle=24"]),
    "forest": ("forest.json", ["film.width=96", "film.height=54"], 4, 2e-3,
               # the oak's width decay 0.68 -> 0.64: RMSE 7.9e-3
               ["prototypes.oak[0].width_decay=0.64"]),
    "growth": ("growth.json", ["film.width=64", "film.height=64", "frame=16"], 4, 4e-3,
               # one frame later (the time 4 -> 4.25): RMSE 0.029
               ["frame=17"]),
}
SCENES = SceneCases("lsystem", CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_plant_scene_matches_reference(name):
    img = SCENES.check_reference(name)
    assert img.report["nonfinite_samples"] == 0
    assert any(p["name"] == "lsystem" for p in img.report["plugins"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_plant_scene_tolerance_catches_a_small_change(name):
    SCENES.check_control(name)


def rgb(img):
    return np.asarray(img, np.float64)[..., :3]


def test_instanced_plant_renders_as_the_flat_one():
    """Repeated branches placed as parts trace in their piece's space: the same picture as
    the flat plant up to float rounding of the moved rays."""
    settings = ["film.width=64", "film.height=64", "film.jitter=false"]
    scene = REPO / "scenes" / "tree.json"
    instanced = render(scene, spp=1, overrides=settings)
    flat = render(scene, spp=1, overrides=settings + ["objects[1].instancing=false"])
    [note_i] = [n for n in instanced.report["notes"] if n.startswith("objects[1]")]
    [note_f] = [n for n in flat.report["notes"] if n.startswith("objects[1]")]
    assert "stored once" in note_i and "stored once" not in note_f
    difference = np.abs(rgb(instanced) - rgb(flat))
    print("instanced vs flat: mean", difference.mean(), "max", difference.max())
    assert difference.mean() < 1e-3
    # control: a different plant is far away
    other = render(scene, spp=1, overrides=settings + ["objects[1].angle=24"])
    assert np.abs(rgb(other) - rgb(flat)).mean() > 10 * 1e-3


def test_the_frame_sets_the_growth_time():
    """growth.json grows 0.25 a frame: frame 8 is the plant at time 2."""
    settings = ["film.width=32", "film.height=32"]
    scene = REPO / "scenes" / "growth.json"
    by_frame = render(scene, spp=1, overrides=settings + ["frame=8"])
    by_time = render(scene, spp=1, overrides=settings + ["frame=0", "objects[1].timed.time=2"])
    assert np.array_equal(rgb(by_frame), rgb(by_time))
    later = render(scene, spp=1, overrides=settings + ["frame=9"])
    assert not np.array_equal(rgb(later), rgb(by_frame))
    [note] = [n for n in by_frame.report["notes"] if n.startswith("objects[1]")]
    assert note.startswith("objects[1]: tDOL-system at time 2: ")


def test_report_gives_counts_memory_and_build_time():
    img = render(REPO / "scenes" / "tree.json", spp=1, overrides=["film.width=16", "film.height=16"])
    [note] = [n for n in img.report["notes"] if n.startswith("objects[1]")]
    print(note)
    # Figure 1.25 at n = 7: 77,399 modules; the branches and leaves are those the turtle draws.
    assert note.startswith("objects[1]: L-system of 7 steps, 77,399 modules: ")
    assert " MiB built in " in note and "generated in " in note


def regenerate():
    SCENES.regenerate()


if __name__ == "__main__":
    main(regenerate)
