"""Writes scenes/forest.json: 1,000 instances of three plant prototypes (two stochastic
L-systems of different seeds and a fractal tree) on a jittered grid over rolling ground.

    .venv/bin/python benchmarks/lsystem/make_forest.py

The positions come from a fixed seed, so the file is reproducible."""
import json
import math
import random
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

STOCHASTIC_TREE = {
    "type": "lsystem", "material": "plant", "iterations": 7, "angle": 30,
    "axiom": "!(0.09)F(0.7)A(6)",
    "productions": [
        "A(n) : n == 0 -> ['{-f(0.12)+f(0.12)+f(0.12)-|-f(0.12)+f(0.12)+f(0.12)}]/(90)['^(40){-f(0.1)+f(0.1)+f(0.1)-|-f(0.1)+f(0.1)+f(0.1)}]",
        {"rule": "A(n) : n > 0 -> !F(0.45)[&(28)A(n-1)]/(137.5)[&(34)A(n-1)]/(137.5)[&(24)A(n-1)]", "probability": 0.55},
        {"rule": "A(n) : n > 0 -> !F(0.5)[&(36)A(n-1)]/(160)[&(22)A(n-1)]", "probability": 0.45},
    ],
    "width_decay": 0.68,
    "colors": [[0.3, 0.2, 0.12], [0.2, 0.45, 0.12]],
}


def main():
    rng = random.Random(2026)
    tree = {
        "type": "tree", "material": "plant", "depth": 6, "length": 1.4, "radius": 0.09, "taper": 0.75,
        "leaf_size": 0.6,
        "generator": [
            {"start": [0, 0, 0], "end": [0, 0.42, 0], "replace": False},
            {"start": [0, 0.42, 0], "end": [0.26, 0.86, 0.04], "roll": 30},
            {"start": [0, 0.42, 0], "end": [-0.2, 0.8, 0.22], "roll": 150},
            {"start": [0, 0.42, 0], "end": [0.04, 0.9, -0.26], "roll": 260},
        ],
        "colors": [[0.34, 0.26, 0.18], [0.3, 0.5, 0.14]],
    }
    prototypes = {
        "oak": [dict(STOCHASTIC_TREE, seed=1)],
        "elm": [dict(STOCHASTIC_TREE, seed=2)],
        "fractal": [tree],
    }
    names = ["oak", "elm", "fractal"]
    objects = [{"type": "quad", "name": "ground", "material": "ground", "corner": [-60, 0, -60],
                "edge_u": [0, 0, 120], "edge_v": [120, 0, 0]}]
    # 40 x 25 cells of 2.4 units, each tree jittered in its cell, turned and scaled.
    for row in range(25):
        for column in range(40):
            x = (column - 19.5) * 2.4 + rng.uniform(-0.8, 0.8)
            z = -row * 2.4 - 2 + rng.uniform(-0.8, 0.8)
            objects.append({"type": "instance", "prototype": names[rng.randrange(3)],
                            "transform": [{"scale": round(rng.uniform(0.9, 1.5), 3)},
                                          {"rotate": [0, 1, 0, round(rng.uniform(0, 360), 1)]},
                                          {"translate": [round(x, 3), 0, round(z, 3)]}]})
    scene = {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 3.2, 9], "look_at": [0, 1.2, -14], "up": [0, 1, 0], "fov": 55},
        "film": {"width": 640, "height": 360, "spp": 16, "seed": 0, "filter": "box"},
        "integrator": {"type": "path", "max_depth": 3},
        "textures": {"plant": {"type": "attribute", "name": "color", "default": [0.3, 0.2, 0.1]}},
        "lights": [
            {"type": "environment", "radiance": [0.5, 0.62, 0.8]},
            {"type": "directional", "name": "sun", "direction": [-0.5, -0.8, -0.35], "intensity": [2.8, 2.5, 2.1]},
        ],
        "materials": {
            "plant": {"type": "diffuse", "reflectance": {"texture": "plant"}},
            "ground": {"type": "diffuse", "reflectance": [0.3, 0.27, 0.18]},
        },
        "prototypes": prototypes,
        "objects": objects,
    }
    text = json.dumps(scene, indent=None, separators=(", ", ": "))
    # One object a line, for diffs.
    text = text.replace('{"type": "instance"', '\n    {"type": "instance"')
    (REPO / "scenes" / "forest.json").write_text(text + "\n")


if __name__ == "__main__":
    main()
