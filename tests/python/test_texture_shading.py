"""Textures through the whole renderer: Blinn bump mapping against its closed form on a
plane, alpha cut-outs for camera and shadow rays, textured transparency, and what the
report says about them. Top-down orthographic views, one sample at each pixel centre."""
import math

import numpy as np
import pytest

from render_helpers import TopDownOrtho, effect, floor_quad, phong, render

CAM = TopDownOrtho(32, 32, 8.0)  # pixel 0.25: the floor quad of half 5 fills the view
HALF = 5.0


def waves_scene(light_dir, amplitude=0.3, fu=2.0, fv=3.0, scale=1.0, bump=True):
    material = phong(kd=0.8)
    if bump:
        material["bump"] = {"texture": "h", "scale": scale}
    return {
        "lancer": 1, "camera": CAM.camera(), "film": CAM.film(aovs=["normal"]),
        "integrator": {"type": "whitted"},
        "textures": {"h": {"type": "waves", "amplitude": amplitude, "fu": fu, "fv": fv}},
        "materials": {"m": material},
        "lights": [{"type": "directional", "direction": light_dir, "intensity": 3.0, "shadows": False}],
        "objects": [floor_quad("m", half=HALF)],
    }


def expected_bump_radiance(light_dir, amplitude=0.3, fu=2.0, fv=3.0, scale=1.0):
    """Blinn's M = N + D for the floor quad P(u,v) = (-5 + 10u, 0, 5 - 10v): P'_u = (10,0,0),
    P'_v = (0,0,-10), N = (0,100,0), n x P'_v = (-10,0,0), n x P'_u = (0,0,-10), so
    M = (-10 F_u, 100, 10 F_v); radiance kd/pi E cos(M, L) times the terminator term."""
    L = -np.asarray(light_dir, float)
    L /= np.linalg.norm(L)
    out = np.zeros((CAM.height, CAM.width))
    for j in range(CAM.height):
        for i in range(CAM.width):
            x, z = CAM.world(i, j)
            u, v = (x + HALF) / (2 * HALF), (HALF - z) / (2 * HALF)
            fu_ = scale * amplitude * 2 * math.pi * fu * math.cos(2 * math.pi * fu * u) * math.sin(2 * math.pi * fv * v)
            fv_ = scale * amplitude * 2 * math.pi * fv * math.sin(2 * math.pi * fu * u) * math.cos(2 * math.pi * fv * v)
            m = np.array([-10 * fu_, 100.0, 10 * fv_])
            m /= np.linalg.norm(m)
            cos_s, cos_g, cos_gs = m @ L, L[1], m[1]
            g = min(1.0, cos_g / (cos_s * cos_gs)) if cos_s > 0 else 0.0
            shadowing = -g ** 3 + g ** 2 + g
            out[j, i] = 0.8 / math.pi * 3.0 * max(cos_s, 0.0) * shadowing
    return out


@pytest.mark.parametrize("light_dir", [[0, -1, 0], [-0.6, -1, 0.3]])
def test_bump_on_a_plane_matches_blinns_closed_form(light_dir):
    img = render(waves_scene(light_dir))
    expected = expected_bump_radiance(light_dir)
    got = np.asarray(img)[..., 0]
    err = np.max(np.abs(got - expected) / np.maximum(expected, 1e-3))
    print(f"bump closed form, light {light_dir}: max relative error {err:.2e}")
    assert err < 1e-4
    # Control: a bump 10% stronger is far outside that tolerance.
    stronger = expected_bump_radiance(light_dir, scale=1.1)
    assert np.max(np.abs(got - stronger) / np.maximum(stronger, 1e-3)) > 1e-3
    # And the normal AOV shows the perturbed normal.
    normal = np.asarray(img.aovs["normal"])
    assert np.max(np.abs(normal[..., 1])) < 1.0 - 1e-4


def test_bump_report_and_no_bump_control():
    img = render(waves_scene([0, -1, 0]))
    assert effect(img.report, "bump_mapping")["runs"]
    assert effect(img.report, "ray_differentials")["runs"]
    flat = render(waves_scene([0, -1, 0], bump=False))
    assert not effect(flat.report, "bump_mapping")["runs"]
    assert np.allclose(np.asarray(flat)[..., 0], 0.8 / math.pi * 3.0, rtol=1e-5)


def cutout_scene(alpha, light_dir=(0.5, -1, 0.0), shadows=True):
    """A red card at y = 1 (half 2) over a white floor; its alpha is a 4x4 checker of
    opaque (1) and empty (0) squares, or a constant."""
    card = {"type": "quad", "material": "card", "corner": [-2, 1, 2], "edge_u": [4, 0, 0], "edge_v": [0, 0, -4]}
    return {
        "lancer": 1, "camera": CAM.camera(), "film": CAM.film(aovs=[]),
        "integrator": {"type": "whitted"},
        "textures": {"holes": {"type": "checker", "color1": 1, "color2": 0, "scale": 4}},
        "materials": {"card": phong(kd=[0.9, 0.0, 0.0], alpha=alpha), "floor": phong(kd=0.9)},
        "lights": [{"type": "directional", "direction": list(light_dir), "intensity": 2.0, "shadows": shadows}],
        "objects": [card, floor_quad("floor", half=HALF)],
    }


def card_opaque(x, z):
    """The checker on the card: u = (x + 2) / 4, v = (2 - z) / 4; colour1 (alpha 1) on
    the square containing u = v = 0."""
    u, v = (x + 2) / 4, (2 - z) / 4
    if not (0 <= u < 1 and 0 <= v < 1):
        return None
    return (math.floor(u * 4) + math.floor(v * 4)) % 2 == 0


def test_alpha_cuts_holes_for_camera_and_shadow_rays():
    img = render(cutout_scene({"texture": "holes"}))
    rgb = np.asarray(img)
    light = np.array([0.5, -1.0, 0.0])
    cos_floor = 1.0 / np.linalg.norm(light)
    lit_floor = 0.9 / math.pi * 2.0 * cos_floor
    checked = {"card": 0, "lit floor": 0, "shadowed floor": 0}
    for j in range(CAM.height):
        for i in range(CAM.width):
            x, z = CAM.world(i, j)
            if abs(((x + 2) * 4) % 4 - 2) < 1e-6 or abs(((2 - z) * 4) % 4 - 2) < 1e-6:
                continue
            opaque = card_opaque(x, z)
            if opaque:
                assert rgb[j, i, 1] == 0 and rgb[j, i, 0] > 0, (i, j)  # the red card
                checked["card"] += 1
                continue
            # The floor: its shadow ray towards the light crosses y = 1 at x - 0.5.
            blocker = card_opaque(x - 0.5, z)
            if blocker:
                assert np.allclose(rgb[j, i], 0.0, atol=1e-7), (i, j, rgb[j, i])
                checked["shadowed floor"] += 1
            else:
                assert np.allclose(rgb[j, i], lit_floor, rtol=1e-5), (i, j, rgb[j, i])
                checked["lit floor"] += 1
    assert min(checked.values()) > 20, checked
    assert effect(img.report, "alpha_cutouts")["runs"]
    # Control: the same card without alpha hides the floor beneath it entirely.
    solid = np.asarray(render(cutout_scene(1.0)))
    holes = [(i, j) for j in range(CAM.height) for i in range(CAM.width) if card_opaque(*CAM.world(i, j)) is False]
    assert len(holes) > 50
    assert all(solid[j, i, 1] == 0 for i, j in holes)  # red card everywhere
    assert all(rgb[j, i, 1] > 0 or np.all(rgb[j, i] == 0) for i, j in holes)  # floor, lit or shadowed
    assert not effect(render(cutout_scene(1.0)).report, "alpha_cutouts")["runs"]


def test_fractional_alpha_covers_its_fraction():
    # The card alone against the background: coverage is alpha, to sampling noise.
    scene = cutout_scene(0.3, shadows=False)
    scene["objects"] = scene["objects"][:1]
    scene["film"]["jitter"] = True
    img = render(scene, spp=64)
    coverage = np.asarray(img.aovs["alpha"])
    inside = coverage[CAM.height // 4 + 1: 3 * CAM.height // 4 - 1, CAM.width // 4 + 1: 3 * CAM.width // 4 - 1]
    print(f"alpha 0.3: mean coverage {inside.mean():.4f}")
    assert abs(inside.mean() - 0.3) < 0.02
    assert abs(coverage[0, 0]) == 0  # outside the card: background


def test_textured_transparency_blends_by_the_texture():
    scene = cutout_scene(1.0, light_dir=(0, -1, 0), shadows=False)
    scene["materials"]["card"] = phong(kd=[0.9, 0.0, 0.0], transparency={"texture": "holes"})
    scene["textures"]["holes"] = {"type": "checker", "color1": 0.25, "color2": 0.75, "scale": 4}
    rgb = np.asarray(render(scene))
    card = 0.9 / math.pi * 2.0
    for (x, z) in [(-1.75, 1.75), (-1.25, 1.75), (0.25, -0.75)]:
        i, j = int(CAM.column_of(x)), int(CAM.row_of(z))
        t = 0.25 if card_opaque(x, z) else 0.75
        # I = t I_behind + (1 - t) I_surface (seed 3.3): red from the card, white floor behind.
        assert rgb[j, i, 0] == pytest.approx(t * card + (1 - t) * card, rel=1e-5)
        assert rgb[j, i, 1] == pytest.approx(t * card, rel=1e-5)


def test_bump_from_an_image_height_map_takes_finite_differences(tmp_path):
    """The waves height F stored in a float image: bump then differentiates the lookups by
    central differences at half the pixel footprint (du = 0.0125 here). With bilinear
    lookups that matches the closed form to the difference quotient's error,
    (2 pi f du)^2 / 6 ~ 0.4% of F'. Trilinear lookups filter the height over the
    footprint first (a MIP level of ~25 texels), which flattens the bump a little more:
    the antialiased bump, weaker than the point-sampled one."""
    import lancer
    n = 1024
    v, u = (np.mgrid[0:n, 0:n] + 0.5) / n
    v = 1 - v  # row 0 is the top of the image: v = 1
    height = np.sin(2 * math.pi * 2.0 * u) * np.sin(2 * math.pi * 3.0 * v)
    lancer.write_image(np.repeat(height[..., None], 3, axis=2).astype(np.float32), tmp_path / "height.exr")
    light = [-0.6, -1, 0.3]
    expected = expected_bump_radiance(light)
    flat = expected_bump_radiance(light, scale=0.0)
    results = {}
    for filt in ("bilinear", "trilinear"):
        scene = waves_scene(light, scale=0.3)
        scene["textures"]["h"] = {"type": "image", "file": str(tmp_path / "height.exr"), "colorspace": "raw",
                                  "filter": filt}
        got = np.asarray(render(scene))[..., 0]
        results[filt] = (np.max(np.abs(got - expected) / expected), np.mean(np.abs(got - flat)))
    stronger = np.max(np.abs(expected_bump_radiance(light, scale=1.1) - expected) / expected)
    print(f"image height map: bilinear max relative error {results['bilinear'][0]:.2e}, "
          f"trilinear {results['trilinear'][0]:.2e}; a 10% stronger bump differs by {stronger:.2e}")
    assert results["bilinear"][0] < 5e-3
    assert stronger > 4 * results["bilinear"][0]
    assert results["trilinear"][0] < 5e-2
    assert results["trilinear"][1] < results["bilinear"][1]  # filtered: less bump contrast


def test_normal_map_sets_the_tangent_space_normal():
    """A constant tangent-space normal (0.3, -0.3, 0.9055) on the floor quad: T = P'_u = +x,
    B = n x T turned towards P'_v = -z, n = +y, so the world normal is (0.3, 0.9055, 0.3).
    (Tilted much further, the eye-side fix would bend it: the camera looks straight down.)"""
    nz = math.sqrt(1 - 2 * 0.3 ** 2)
    local = np.array([0.3, -0.3, nz])
    colour = list(0.5 + 0.5 * local)
    scene = waves_scene([0, -1, 0], bump=False)
    scene["textures"]["nm"] = {"type": "checker", "color1": colour, "color2": colour}
    scene["materials"]["m"]["normal_map"] = {"texture": "nm"}
    img = render(scene)
    normal = np.asarray(img.aovs["normal"])
    expected = np.array([0.3, nz, 0.3])
    assert np.allclose(normal, expected, atol=1e-5), normal[0, 0]
    # Lit from straight above: kd/pi E cos, cos = n_y, times the terminator term (G >= 1 here).
    assert np.allclose(np.asarray(img)[..., 0], 0.8 / math.pi * 3.0 * nz, rtol=1e-5)
    # Control: the flat map (0.5, 0.5, 1) leaves the normal alone.
    scene["textures"]["nm"] = {"type": "checker", "color1": [0.5, 0.5, 1.0], "color2": [0.5, 0.5, 1.0]}
    flat = np.asarray(render(scene).aovs["normal"])
    assert np.allclose(flat, [0, 1, 0], atol=1e-6)


def receding_scene(image, filt, spp):
    """A ground quad 200 units deep under a low camera; the image (a fine checker) is
    tiled 400 times along each edge, so its squares shrink far below a pixel towards
    the horizon."""
    return {
        "lancer": 1,
        "camera": {"type": "perspective", "position": [0, 1, 0], "look_at": [0, 0.6, -10], "fov": 40},
        "film": {"width": 64, "height": 32, "spp": spp, "filter": "box", "aovs": []},
        "integrator": {"type": "whitted"},
        "textures": {"c": {"type": "image", "file": str(image), "colorspace": "raw", "filter": filt,
                           "uv_scale": 400}},
        "materials": {"m": phong(kd={"texture": "c"})},
        "lights": [{"type": "ambient", "intensity": 1.0}],
        "objects": [{"type": "quad", "material": "m", "corner": [-100, 0, 0], "edge_u": [200, 0, 0],
                     "edge_v": [0, 0, -200]}],
    }


def test_receding_checkerboard_does_not_alias_with_filtered_lookups(tmp_path):
    """The pixel's true value is the texture averaged over its footprint: a render with
    many point samples converges to it. At 1 spp, point lookups ('closest') alias (noise
    and moire towards the horizon); MIP-filtered ones stay close to the converged image."""
    import lancer
    n = 64
    y, x = np.mgrid[0:n, 0:n]
    checker = (((x // 4) + (y // 4)) % 2).astype(np.float32) * 0.8 + 0.1
    lancer.write_image(np.repeat(checker[..., None], 3, axis=2), tmp_path / "checker.exr")
    reference = np.asarray(render(receding_scene(tmp_path / "checker.exr", "closest", 256), spp=256))
    errors = {}
    for filt in ("closest", "trilinear", "anisotropic"):
        img = np.asarray(render(receding_scene(tmp_path / "checker.exr", filt, 1), spp=1))
        errors[filt] = float(np.sqrt(np.mean((img - reference) ** 2)))
    print("receding checker, RMSE at 1 spp against 256 spp point sampling:",
          ", ".join(f"{k} {v:.4f}" for k, v in errors.items()))
    assert errors["trilinear"] < 0.5 * errors["closest"]
    assert errors["anisotropic"] < 0.5 * errors["closest"]


@pytest.mark.parametrize("material,key,value", [("cook_torrance", "roughness", 0.35), ("phong", "shininess", 0.6)])
def test_scalar_parameters_take_textures(material, key, value):
    """A texture whose scalar is `value` everywhere gives the same image as the number."""
    def scene(param):
        s = waves_scene([-0.6, -1, 0.3], bump=False)
        s["materials"]["m"] = {"type": material, "kd": 0.5, "ks": 0.3, key: param}
        s["textures"]["k"] = {"type": "checker", "color1": value, "color2": value}
        return s
    constant = np.asarray(render(scene(value)))
    textured = render(scene({"texture": "k"}))
    assert np.array_equal(np.asarray(textured), constant)
    assert effect(textured.report, "textures")["runs"]
    other = np.asarray(render(scene(value * 1.5)))  # control: the parameter shows in the image
    assert np.max(np.abs(other - constant)) > 1e-3


def aov_scene(objects, textures, materials):
    return {"lancer": 1, "camera": {"type": "perspective", "position": [0, 0, 8], "look_at": [0, 0, 0], "fov": 40},
            "film": {"width": 32, "height": 32, "spp": 1, "jitter": False}, "integrator": {"type": "aov"},
            "textures": textures, "materials": materials, "objects": objects}


def test_csg_parts_show_solid_textures_in_the_csg_object_space():
    """A csg's own transform defines its object space, also for parts that have their own
    transform: the part then shows the pattern a plain shape at the same place in that
    space shows."""
    textures = {"f": {"type": "fbm", "scale": 3}}
    materials = {"m": phong(kd={"texture": "f"})}
    plain = aov_scene([{"type": "sphere", "center": [0.5, 0, 0], "radius": 1, "material": "m",
                        "transform": [{"scale": 2}]}], textures, materials)
    part = aov_scene([{"type": "csg", "op": "union", "material": "m", "transform": [{"scale": 2}],
                       "left": {"type": "sphere", "radius": 1, "transform": [{"translate": [0.5, 0, 0]}]},
                       "right": {"type": "sphere", "center": [0, 0, -50], "radius": 0.1}}], textures, materials)
    a, b = np.asarray(render(plain)), np.asarray(render(part))
    assert np.max(np.abs(a - b)) < 1e-4
    assert np.ptp(a) > 0.1  # the pattern is there


def test_gouraud_with_bump_is_lit_per_hit_and_says_so():
    scene = waves_scene([0, -1, 0])
    scene["objects"][0] = {"type": "mesh", "material": "m", "vertices": [-5, 0, 5, 5, 0, 5, 5, 0, -5, -5, 0, -5],
                           "indices": [0, 1, 2, 0, 2, 3], "uvs": [0, 0, 1, 0, 1, 1, 0, 1], "shading": "gouraud"}
    img = render(scene)
    assert any("lights it per hit" in note for note in img.report["notes"]), img.report["notes"]
    flat = render(waves_scene([0, -1, 0], bump=False))
    assert np.max(np.abs(np.asarray(img) - np.asarray(flat))) > 1e-2  # the bump shows


@pytest.mark.parametrize("bounce", ["mirror", "glass"])
def test_footprints_follow_mirror_and_refraction_bounces(tmp_path, bounce):
    """The receding checker seen only through a mirror floor (reflected onto a ceiling at
    y = 2) or a glass floor (ior 1.5, refracted onto a plane at y = -2); camera rays do not
    see the textured plane. The bounced rays carry the differentials on, so 1-spp trilinear
    lookups stay close to the converged image, as in the direct view; bilinear lookups
    (the finest level: what trilinear would read without a footprint) alias."""
    import lancer
    n = 64
    y, x = np.mgrid[0:n, 0:n]
    checker = (((x // 4) + (y // 4)) % 2).astype(np.float32) * 0.8 + 0.1
    lancer.write_image(np.repeat(checker[..., None], 3, axis=2), tmp_path / "checker.exr")

    def scene(filt, spp):
        s = receding_scene(tmp_path / "checker.exr", filt, spp)
        s["materials"]["floor"] = ({"type": "phong", "kd": 0, "kr": 1} if bounce == "mirror"
                                   else {"type": "phong", "kd": 0, "kt": 1, "ior": 1.5})
        height = 2 if bounce == "mirror" else -2
        textured = ({"corner": [-100, height, 0], "edge_u": [0, 0, -200], "edge_v": [200, 0, 0]} if bounce == "mirror"
                    else {"corner": [-100, height, 0], "edge_u": [200, 0, 0], "edge_v": [0, 0, -200]})
        s["objects"] = [
            {"type": "quad", "material": "floor", "corner": [-100, 0, 0], "edge_u": [200, 0, 0],
             "edge_v": [0, 0, -200]},
            dict(textured, type="quad", material="m", visible_to_camera=False),
        ]
        return s

    reference = np.asarray(render(scene("closest", 256), spp=256))
    errors = {f: float(np.sqrt(np.mean((np.asarray(render(scene(f, 1), spp=1)) - reference) ** 2)))
              for f in ("closest", "bilinear", "trilinear")}
    print(f"checker seen only through a {bounce}, RMSE at 1 spp against 256 spp point sampling:",
          ", ".join(f"{k} {v:.4f}" for k, v in errors.items()))
    assert errors["trilinear"] < 0.5 * errors["bilinear"]
    assert errors["trilinear"] < 0.5 * errors["closest"]
