#!/usr/bin/env python3
"""Writes the meshes the hair scenes grow their strands on (scenes/hair.json, fur.json,
beard.json): a UV sphere (ball.obj), an egg-shaped head (head.obj) and the parts of the
same surface that carry hair: the scalp (scalp.obj), the jaw and chin (beard.obj) and the
upper lip (moustache.obj). Each part is the head's own triangles, pushed out by 0.2% so
that roots sit just above the skin. Deterministic; run from anywhere:

    python3 scenes/data/make_hair_data.py
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def uv_sphere(nu, nv, radii=(1.0, 1.0, 1.0)):
    """Vertices (x, y, z, u, v) and triangles of a UV sphere about +y."""
    verts = []
    for j in range(nv + 1):
        v = j / nv
        theta = math.pi * v
        for i in range(nu + 1):
            u = i / nu
            phi = 2 * math.pi * u
            x = math.sin(theta) * math.cos(phi)
            y = -math.cos(theta)
            z = math.sin(theta) * math.sin(phi)
            verts.append((radii[0] * x, radii[1] * y, radii[2] * z, u, v))
    tris = []
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            b, c, d = a + 1, a + nu + 2, a + nu + 1
            if j > 0:
                tris.append((a, c, b))
            if j < nv - 1:
                tris.append((a, d, c))
    return verts, tris


def write_obj(name, verts, tris, keep=None, inflate=1.0):
    """Writes the triangles for which keep(centroid) holds, with only the vertices they use."""
    chosen = [t for t in tris if keep is None or keep(*centroid(verts, t))]
    used = sorted({i for t in chosen for i in t})
    index = {old: new + 1 for new, old in enumerate(used)}
    with open(os.path.join(HERE, name), "w") as out:
        out.write("# written by make_hair_data.py\n")
        for i in used:
            x, y, z, u, v = verts[i]
            out.write(f"v {x * inflate:.5f} {y * inflate:.5f} {z * inflate:.5f}\nvt {u:.5f} {v:.5f}\n")
        for t in chosen:
            out.write("f " + " ".join(f"{index[i]}/{index[i]}" for i in t) + "\n")


def centroid(verts, t):
    return tuple(sum(verts[i][k] for i in t) / 3 for k in range(3))


def main():
    ball, ball_tris = uv_sphere(48, 24)
    write_obj("ball.obj", ball, ball_tris)
    # The head: an egg 0.8 wide, 1 tall, 0.9 deep, facing +z.
    head, head_tris = uv_sphere(64, 32, (0.8, 1.0, 0.9))
    write_obj("head.obj", head, head_tris)
    write_obj("scalp.obj", head, head_tris, lambda x, y, z: y > 0.25 or (z < -0.1 and y > -0.45), 1.002)
    write_obj("beard.obj", head, head_tris, lambda x, y, z: y < -0.5 and z > 0.3, 1.002)
    write_obj("moustache.obj", head, head_tris, lambda x, y, z: -0.45 < y < -0.33 and z > 0.62 and abs(x) < 0.4, 1.002)


if __name__ == "__main__":
    main()
