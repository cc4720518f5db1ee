"""The "image" texture (plugin textures) in a render: a known texel lands at a known pixel.

An orthographic camera looks straight down at a square quad that fills the view, with
as many pixels as the image has texels (8 x 8), one sample per pixel at its centre
(film.jitter false). The quad's material is phong with kd = the texture and ks = 0,
lit only by an ambient light of intensity 1, so under whitted each pixel's radiance is
kd itself: pixel (i, j) shows texel (i, j) (texel rows counted from the image's top,
v = 0 at its bottom row). With fewer pixels than texels, trilinear filtering over the
camera's ray-differential footprint gives each pixel the mean of the texels it covers.
Textures are written here (PNG through lancer.write_image, EXR linear) and converted into
a texture cache inside the test's tmp_path ($LANCER_TEXTURE_CACHE)."""
import numpy as np
import pytest

import lancer
from render_helpers import TopDownOrtho, effect, floor_quad, render

N = 8
CAM = TopDownOrtho(N, N, 2.0)  # the view is the 2 x 2 quad: pixel (i, j) <-> texel (i, j)


def srgb_to_linear(c):
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def texel_bytes():
    """8 x 8 x 3 bytes, every texel different (rows from the top)."""
    j, i = np.mgrid[0:N, 0:N]
    return np.stack([30 * i + 3 * j + 10, 200 - 25 * j, 3 * (8 * i + j) + 20], axis=-1).astype(np.int64)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("LANCER_TEXTURE_CACHE", str(folder))
    return folder


@pytest.fixture
def png(tmp_path):
    """An 8-bit sRGB PNG holding texel_bytes(), checked byte for byte."""
    path = tmp_path / "texels.png"
    lancer.write_image(srgb_to_linear(texel_bytes() / 255.0).astype(np.float32), path)  # encoded back to sRGB
    stored = np.rint(lancer.read_image(path)[..., :3] * 255).astype(np.int64)
    assert (stored == texel_bytes()).all()
    return path


def scene(texture):
    return {
        "lancer": 1,
        "camera": CAM.camera(),
        "film": CAM.film(),
        "background": 0,
        "integrator": {"type": "whitted", "max_depth": 2},
        "lights": [{"type": "ambient", "intensity": 1}],
        "textures": {"img": texture},
        "materials": {"m": {"type": "phong", "kd": {"texture": "img"}, "ks": 0}},
        "objects": [floor_quad("m", half=1.0)],
    }


def test_closest_texel_lands_at_its_pixel(png, cache):
    img = render(scene({"type": "image", "file": str(png), "filter": "closest"}))
    assert img.shape == (N, N, 3)
    # The PNG is sRGB: decoded once into the cache as half floats (11 significant bits).
    expected = srgb_to_linear(texel_bytes() / 255.0)
    np.testing.assert_allclose(img, expected, rtol=2.0 ** -11, atol=1e-7)
    # Each pixel is its own texel and no other: the nearest texel colour to every pixel is its own.
    flat = expected.reshape(-1, 3)
    nearest = np.argmin(((img.reshape(-1, 1, 3) - flat[None]) ** 2).sum(-1), axis=1)
    assert (nearest == np.arange(N * N)).all()
    # One cache entry; the report names the plugin type and the textures effect.
    assert len(list(cache.iterdir())) == 1
    assert {"name": "textures", "types": ["image"]} in img.report["plugins"]
    assert effect(img.report, "textures")["runs"]


def test_raw_keeps_the_bytes(png, cache):
    img = render(scene({"type": "image", "file": str(png), "filter": "closest", "colorspace": "raw"}))
    np.testing.assert_allclose(img, texel_bytes() / 255.0, rtol=0, atol=1e-6)


@pytest.mark.parametrize("pixels", [8, 4, 2])
def test_trilinear_averages_the_pixel_footprint(tmp_path, cache, pixels):
    # Random linear-light texels (EXR: linear, no colour conversion). With `pixels` x
    # `pixels` pixels, each pixel's footprint (from the camera's ray differentials) spans
    # k = 8 / pixels texels along each axis, so trilinear filtering reads MIP level log2(k),
    # whose texel under the pixel centre is the box average of the k x k texels the pixel
    # covers (make_texture's box downsampling). Checked within float rounding.
    rng = np.random.default_rng(3)
    texels = rng.uniform(0.05, 0.9, (N, N, 3)).astype(np.float32)
    path = tmp_path / "random.exr"
    lancer.write_image(texels, path)
    cam = TopDownOrtho(pixels, pixels, 2.0)
    k = N // pixels
    box = texels.reshape(pixels, k, pixels, k, 3).mean(axis=(1, 3))

    def shot(filter_):
        s = scene({"type": "image", "file": str(path), "filter": filter_})
        s["camera"], s["film"] = cam.camera(), cam.film()
        return render(s)

    for filter_ in ("trilinear", "anisotropic"):
        img = shot(filter_)
        assert effect(img.report, "ray_differentials")["runs"]
        np.testing.assert_allclose(img, box, rtol=0, atol=1e-6, err_msg=filter_)
    # Closest ignores the footprint: one texel per pixel, not their mean.
    if k > 1:
        assert np.abs(shot("closest") - box).max() > 0.05


def test_uv_scale_repeats_the_image(png, cache):
    # uv_scale 2 shows the image twice along each edge. Offset by half a texel,
    # s = 2u + 1/16 and t = 1 - (2v - 1/16) put pixel (i, j)'s centre on the centre of
    # texel (2i + 1, 2j + 1) (mod 8, periodic).
    img = render(scene({"type": "image", "file": str(png), "filter": "closest", "uv_scale": 2,
                        "uv_offset": [0.5 / N, -0.5 / N]}))
    expected = srgb_to_linear(texel_bytes() / 255.0)
    rows = (2 * np.arange(N) + 1) % N
    np.testing.assert_allclose(img, expected[rows][:, rows], rtol=2.0 ** -11, atol=1e-7)


def test_second_load_reuses_the_cache(png, cache):
    first = render(scene({"type": "image", "file": str(png)}))
    (entry,) = cache.iterdir()
    stamp = entry.stat().st_mtime_ns
    second = render(scene({"type": "image", "file": str(png)}))
    assert [p.name for p in cache.iterdir()] == [entry.name]
    assert entry.stat().st_mtime_ns == stamp
    np.testing.assert_array_equal(first, second)


def test_spherical_mapping_is_the_sphere_uv(tmp_path, cache):
    # On a sphere at the origin the spherical projection of objectP is the sphere's own
    # (u,v), and its analytic footprint agrees with the one the integrator derives from
    # the sphere's dp/du, dp/dv: the renders match, trilinear included.
    rng = np.random.default_rng(5)
    path = tmp_path / "latlong.exr"
    lancer.write_image(rng.uniform(0.05, 0.9, (16, 32, 3)).astype(np.float32), path)

    def shot(filter_, mapping=None):
        texture = {"type": "image", "file": str(path), "filter": filter_}
        if mapping:
            texture["mapping"] = mapping
        s = scene(texture)
        s["camera"] = {"type": "perspective", "position": [0.3, 0.8, 4], "look_at": [0, 0, 0], "fov": 35}
        s["film"] = {"width": 64, "height": 64, "spp": 1, "jitter": False}
        s["objects"] = [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]
        return render(s)

    for filter_ in ("closest", "bilinear", "trilinear"):
        uv, projected = shot(filter_), shot(filter_, {"type": "spherical"})
        assert uv.max() > 0.05  # the sphere fills part of the view
        np.testing.assert_allclose(projected, uv, rtol=0, atol=1e-5, err_msg=filter_)
