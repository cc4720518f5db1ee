"""Scenes that use no medium, pass or curve render bit for bit as they did before the
core was opened for them (commit 8d76175): no new code runs on their paths.

The hashes in tests/reference/bit_identical.json are of the RGB, alpha and AOV arrays
of each scene in scenes/ at 48 x 36, 2 spp, rendered by that commit's build:

    PYTHONPATH=<that build>/python python tests/python/test_bit_identical.py > tests/reference/bit_identical.json

A change that is meant to alter images regenerates them the same way, and says so. So
far: `textures` after the fix of a dangling reference in the loader's object-space maps
(104cd71; the solid textures' footprints on transformed objects), made by that commit.

The hashes depend on the CPU: Embree picks its kernels by instruction set, and on the
AMD EPYC (AVX-512) CI machine of 2026-12-24 9 of the 12 scenes hash differently from the
machine that made them, with the same code. They were regenerated there by 5ada261's
build (the last commit before the volumes plugin), whose images the next commit's build
then matched bit for bit on all 12.

Since film.sampler exists (50ede63) the default sampler is "zsobol", which changes every
image by design; the hashes are of the "independent" sampler, the one all images used
before, which this test sets: its samples must still come out bit for bit the same."""
import hashlib
import json
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
OVERRIDES = ["film.width=48", "film.height=36", "film.spp=2", "film.sampler=independent"]
SCENES = sorted(p.stem for p in (ROOT / "scenes").glob("*.json"))
# Scenes made after 8d76175 for what it could not render: they have no earlier image.
NEWER = {"media", "hair", "fur", "beard", "cloud", "smoke", "fire", "fireworks", "cornell_radiosity", "room_radiosity",
         "tree", "forest", "growth", "turntable"}


def image_hash(lancer, name):
    img = lancer.load(str(ROOT / "scenes" / f"{name}.json"), overrides=OVERRIDES).render(threads=2)
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.asarray(img), dtype=np.float32).tobytes())
    for key in sorted(img.aovs):
        h.update(key.encode())
        h.update(np.ascontiguousarray(img.aovs[key], dtype=np.float32).tobytes())
    return h.hexdigest()


def reference():
    return json.loads((ROOT / "tests" / "reference" / "bit_identical.json").read_text())


@pytest.mark.parametrize("name", SCENES)
def test_scene_renders_bit_for_bit_as_before(name):
    import lancer
    expected = reference()
    if name in NEWER:
        assert name not in expected
        return
    assert name in expected, f"scenes/{name}.json is new: add its hash (see this file's docstring), or to NEWER"
    assert image_hash(lancer, name) == expected[name]


def test_the_hash_sees_one_ulp():
    """Control: the hash of an image changed by one ulp in one channel differs."""
    a = np.ones((4, 4, 3), np.float32)
    b = a.copy()
    b[2, 1, 0] = np.nextafter(np.float32(1), np.float32(2))
    assert hashlib.sha256(a.tobytes()).hexdigest() != hashlib.sha256(b.tobytes()).hexdigest()


if __name__ == "__main__":
    import lancer
    print(json.dumps({name: image_hash(lancer, name) for name in SCENES if name not in NEWER}, indent=1))
