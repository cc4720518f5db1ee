"""The memory limit (core/plugin/memory_budget.h): a scene whose film or subdivision
would need more than --max-memory (default 80% of MemTotal) fails at once with one line
naming the file and JSON path, before allocating, instead of being killed by the OOM
killer. Every case has a control that fits."""
import json
import subprocess
import time

import pytest


def run(cli, *args, cwd, timeout=60):
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def format_bytes(n):
    """core/plugin/memory_budget.cpp's formatBytes."""
    if n < 1024:
        return f"{n} bytes"
    value, units = n / 1024, ["KiB", "MiB", "GiB", "TiB", "PiB", "EiB"]
    u = 0
    while value >= 1024 and u < 5:
        value, u = value / 1024, u + 1
    return f"{value:.1f} {units[u]}"


def default_limit():
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) * 1024 // 10 * 8
    pytest.skip("no /proc/meminfo")


def write_scene(folder, **parts):
    scene = {"lancer": 1, "film": {"width": 16, "height": 12, "spp": 1},
             "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 50},
             "lights": [{"type": "point", "position": [0, 3, 3], "intensity": 10}],
             "objects": [{"type": "sphere", "radius": 1}]}
    scene.update(parts)
    path = folder / "s.json"
    path.write_text(json.dumps(scene))
    return path


CUBE = {"type": "subdiv", "mode": "uniform",
        "vertices": [[-1, -1, -1], [1, -1, -1], [-1, 1, -1], [1, 1, -1],
                     [-1, -1, 1], [1, -1, 1], [-1, 1, 1], [1, 1, 1]],
        "faces": [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]}


def grid(n):
    """An n x n grid of quads in the plane z = 0, as a subdiv control mesh."""
    vertices = [[x / n, y / n, 0] for y in range(n + 1) for x in range(n + 1)]
    faces = [[y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x + 1, (y + 1) * (n + 1) + x]
             for y in range(n) for x in range(n)]
    return {"type": "subdiv", "mode": "uniform", "vertices": vertices, "faces": faces}


def test_film_inside_the_pixel_limit_but_beyond_max_memory(lancer_cli, tmp_path):
    scene = write_scene(tmp_path, film={"width": 4000, "height": 3000, "spp": 1})
    out = tmp_path / "X.exr"
    start = time.monotonic()
    r = run(lancer_cli, "render", "s.json", "-o", str(out), "--max-memory", "512M", cwd=tmp_path)
    # 12,000,000 pixels x (44 bytes of sums + 2 x 11 float channels) = 1.5 GiB.
    assert (r.returncode, r.stderr) == (1, "lancer: s.json: film: the film (4000 x 3000, 11 channels) would need "
                                           "1.5 GiB, more than the memory limit of 512.0 MiB\n")
    assert time.monotonic() - start < 5  # refused at load, nothing rendered
    assert not out.exists()
    r = run(lancer_cli, "info", "s.json", "--max-memory", "0.5G", cwd=tmp_path)
    assert r.returncode == 1 and "more than the memory limit of 512.0 MiB" in r.stderr
    # Control: the same scene fits 2G (info builds it and stops there).
    r = run(lancer_cli, "info", str(scene), "--max-memory", "2G", cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_the_largest_film_against_the_default_limit(lancer_cli, tmp_path):
    # 16384 x 16384 is the pixel limit; with every AOV the film needs 44 GiB.
    write_scene(tmp_path, film={"width": 16384, "height": 16384, "spp": 1,
                                "aovs": ["albedo", "normal", "depth", "variance"]})
    need = 16384 * 16384 * (72 + 2 * 14 * 4)
    limit = default_limit()
    if need <= limit:
        pytest.skip("this machine has the memory for the largest film")
    r = run(lancer_cli, "info", "s.json", cwd=tmp_path)
    assert (r.returncode, r.stderr) == (1, f"lancer: s.json: film: the film (16384 x 16384, 14 channels) would need "
                                           f"{format_bytes(need)}, more than the memory limit of "
                                           f"{format_bytes(limit)}\n")


def test_subdivision_level_that_explodes(lancer_cli, tmp_path):
    # A 32 x 32 grid at level 8: 1024 x 4^8 = 67,108,864 quads, about 37 GiB; before the
    # budget this ran until the OOM killer ended it.
    write_scene(tmp_path, objects=[grid(32) | {"level": 8}])
    quads = 1024 * 4 ** 8
    need = quads * 32 + 2 * quads * 140 + quads * (160 + 5 * 24)
    limit = default_limit()
    film = 16 * 12 * (44 + 2 * 11 * 4)
    assert need > limit, "the machine has more memory than this test assumes"
    start = time.monotonic()
    r = run(lancer_cli, "render", "s.json", "-o", str(tmp_path / "X.exr"), cwd=tmp_path)
    assert (r.returncode, r.stderr) == (1, f"lancer: s.json: objects[0].level: subdivision level 8 ({quads} quads) "
                                           f"would need {format_bytes(need)}, more than the "
                                           f"{format_bytes(limit - film)} left of the memory limit of "
                                           f"{format_bytes(limit)}\n")
    assert time.monotonic() - start < 10
    # Control: level 2 of the same grid renders.
    write_scene(tmp_path, objects=[grid(32) | {"level": 2}])
    r = run(lancer_cli, "render", "s.json", "-o", str(tmp_path / "X.exr"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_subdivision_level_beyond_max_memory(lancer_cli, tmp_path):
    write_scene(tmp_path, objects=[CUBE | {"level": 8}])
    # 24 quads after the first level, x 4^7: 393,216 quads of about 592 bytes each.
    r = run(lancer_cli, "info", "s.json", "--max-memory", "64M", cwd=tmp_path)
    assert (r.returncode, r.stderr) == (1, "lancer: s.json: objects[0].level: subdivision level 8 (393216 quads) "
                                           "would need 222.0 MiB, more than the 64.0 MiB left of the memory limit "
                                           "of 64.0 MiB\n")
    # Control: level 7 (98,304 quads, 55.5 MiB) fits the same limit.
    write_scene(tmp_path, objects=[CUBE | {"level": 7}])
    r = run(lancer_cli, "info", "s.json", "--max-memory", "64M", cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_adaptive_tessellation_that_explodes(lancer_cli, tmp_path):
    cube = {k: v for k, v in CUBE.items() if k != "mode"}
    write_scene(tmp_path, objects=[cube | {"tessellation_rate": 100000, "max_edge_rate": 100000}])
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    # Six quads of rate 100,000: 2 x 10^10 triangles each.
    assert r.returncode == 1
    assert r.stderr.startswith("lancer: s.json: objects[0]: the adaptive tessellation (up to 120000000000 "
                               "triangles) would need "), r.stderr
    assert r.stderr.endswith(", more than the 1024.0 MiB left of the memory limit of 1.0 GiB\n"), r.stderr
    write_scene(tmp_path, objects=[cube | {"tessellation_rate": 8}])  # control
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def png_header_only(width, height):
    """A PNG of a signature, an IHDR for width x height RGBA 8-bit, an IDAT of nothing and
    IEND: about 70 bytes
    that announce an image of any size (a fuzz finding: 117 bytes that made the texture
    conversion allocate 1.1 GB)."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))


def test_texture_that_announces_a_huge_image(lancer_cli, tmp_path):
    (tmp_path / "huge.png").write_bytes(png_header_only(20000, 20000))
    material = {"m": {"type": "diffuse", "reflectance": {"texture": "t"}}}
    write_scene(tmp_path, textures={"t": {"type": "image", "file": "huge.png"}}, materials=material,
                objects=[{"type": "sphere", "radius": 1, "material": "m"}])
    # 20000 x 20000 x 4 channels of float, and the MIP levels (7/3 of it): 13.9 GiB.
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.startswith("lancer: s.json: textures.t.file: converting the texture 'huge.png' (20000 x 20000) "
                               "would need 13.9 GiB, more than the ")
    assert r.stderr.count("\n") == 1
    # Control: an image that fits (16 x 16) gets past the budget to the reader, which finds
    # no pixel data: a different error.
    (tmp_path / "huge.png").write_bytes(png_header_only(16, 16))
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    assert "would need" not in r.stderr


def test_groom_beyond_max_memory(lancer_cli, tmp_path):
    quad = {"type": "quad", "corner": [-1, -1, 0], "edge_u": [2, 0, 0], "edge_v": [0, 2, 0]}
    hair = {"type": "hair", "radius": 0.001, "groom": {"surface": quad, "count": 2000000, "segments": 32}}
    write_scene(tmp_path, objects=[hair])
    # 2,000,000 strands x 33 points x (12 + 12 bytes) + a count each: 1.5 GiB.
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.startswith("lancer: s.json: objects[0].groom: a groom of 2000000 strands would need 1.5 GiB, "
                               "more than the ")
    hair["groom"]["count"] = 20000  # control
    write_scene(tmp_path, objects=[hair])
    r = run(lancer_cli, "info", "s.json", "--max-memory", "1G", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
