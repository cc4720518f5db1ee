"""scenes/hair.json (a head of hair: kajiya_kay under whitted, deep shadow maps),
scenes/fur.json (a furry ball: the energy-conserving `hair` material under path) and
scenes/beard.json (beard and moustache from one groom parameter set) against stored
reference images, at small sizes with fewer strands (the grooms are deterministic for their
seed, so the strands are the same on every machine up to float rounding).

The references: tests/reference/hair_*.exr are the CLI's renders (kept for people to look
at); the .npy files hold their R, G, B as float32, which the tests read. Regenerate them,
after a change meant to alter the images, with

    LANCER_BUILD_DIR=build PYTHONPATH=build/python .venv/bin/python \\
        tests/python/test_scene_hair.py --regenerate

The fur reference was regenerated on the AMD EPYC (AVX-512) machine of 2026-12-24, where
Embree's curve kernels put the 4-spp paths elsewhere (RMSE 0.063 against the old one, with
the old code too: 5ada261's build gives the new image bit for bit).

Tolerance. The same build reproduces each render bit for bit; the tolerances are room for
other compilers and CPUs (Embree's curve solver and the groom's float arithmetic move hit
points by ulps, and at 4 spp a sample that slips past a strand less than a pixel wide is
worth a quarter of the local contrast, hence the looser max abs). Each scene has a control,
a small change of one parameter that must fall outside the tolerance (measured figures in
CONTROLS' comments).
"""
import pytest

from reference_images import SceneCases, main

# name: (scene, settings, spp, rmse tolerance, control settings)
CASES = {
    "hair": ("hair.json", ["film.width=96", "film.height=96", "objects[1].groom.count=8000",
                           "objects[1].groom.segments=8"], 4, 1e-3,
             # kajiya_kay's shininess 60 -> 50: RMSE 1.7e-3
             ["materials.hair.shininess=50"]),
    "fur": ("fur.json", ["film.width=80", "film.height=80", "objects[1].groom.density=800"], 4, 6e-3,
            # the hair material's azimuthal roughness 0.5 -> 0.45: RMSE 0.26 (at 4 spp the paths
            # part ways too)
            ["materials.fur.beta_n=0.45"]),
    "beard": ("beard.json", ["film.width=80", "film.height=80", "objects[1].groom.density=4000",
                             "objects[2].groom.density=4000"], 4, 4e-3,
              # the beard's lean 0.6 (its style's) -> 0.5: RMSE 0.033
              ["objects[1].groom.lean=0.5"]),
}
SCENES = SceneCases("hair", CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_hair_scene_matches_reference(name):
    img = SCENES.check_reference(name)
    assert img.report["nonfinite_samples"] == 0
    assert any(p["name"] == "hair" for p in img.report["plugins"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_hair_scene_tolerance_catches_a_small_change(name):
    SCENES.check_control(name)


def regenerate():
    SCENES.regenerate()


if __name__ == "__main__":
    main(regenerate)
