"""A lancer scene (the JSON dict) as a Mitsuba 3 scene dict for mi.load_dict.

Only what the peer benchmark needs, each mapped to its exact Mitsuba counterpart:
  camera perspective         -> perspective, fov_axis "smaller", to_world look_at
  film (box / gaussian)      -> hdrfilm with rfilter box / gaussian (stddev 0.5)
  integrator path            -> path, the same max_depth (both count segments: 1 = emitters
                                seen directly), rr_depth 3 (lancer's roulette starts at the
                                4th segment, Mitsuba's when depth >= rr_depth)
  diffuse                    -> twosided(diffuse)           (lancer's surfaces reflect on both sides)
  dielectric ior, ext_ior    -> dielectric int_ior = ior, ext_ior = ext_ior (default 1)
  conductor eta/k            -> twosided(conductor eta k)   or roughconductor ggx alpha (not sampled
  conductor reflectance R    -> conductor material "none" with specular_reflectance R
                                (F = R at every angle, lancer's meaning)
  texture checker (uv)       -> checkerboard, to_uv scale S/2 (Mitsuba has 2 squares per uv unit)
  emission / area light      -> area emitter on the shape (one-sided, the geometric normal's side)
  point                      -> point (radiant intensity, the same unit)
  environment file / radiance-> envmap / constant. Both read lat-long maps with u = 0 at -z
                                towards +x and +y up, but they place texels differently: lancer
                                (like pbrt) gives each texel an equal cell in (u, v) and looks up
                                the nearest; Mitsuba puts texel centres at u = i / W and
                                v = j / (H - 1) (rows on the poles) and interpolates bilinearly,
                                which stretches a map by H / (H - 1) in theta (+0.8% power for
                                128 rows). So that both see the same radiance, the map given to
                                Mitsuba is lancer's radiance resampled at Mitsuba's texel
                                centres, 4x finer (envmap_for_mitsuba)
  background (no environment) -> constant emitter (lancer's path integrator treats it so)
  sphere                     -> sphere;  mesh, quad, box -> a PLY file written to tmpdir
  media: homogeneous         -> homogeneous with sigma_t = sigma_a + sigma_s and albedo =
                                sigma_s / sigma_t (RGB), phase hg with the same g (both
                                g > 0 forwards); each a top-level object referenced by id
  media: vdb                 -> heterogeneous with a gridvolume sigma_t: the density grid as a
                                dense .vol written by lancer_vdb_to_vol (voxels at Mitsuba's
                                texel centres, trilinear, clamp), scale x (sigma_a + sigma_s)
                                (grey), albedo sigma_s / sigma_t, the same hg (vdb_medium)
  material "null"            -> null BSDF;  interior / exterior -> the shape's interior /
                                exterior medium;  camera.medium -> the sensor's medium
  integrator path, media     -> volpath (path on surfaces; the same max_depth, which both
                                count with medium scattering events as bounces)
Anything else (phong, cook_torrance, spot, ambient, transparency...) raises ValueError.
"""
import math
import os
import struct

import numpy as np


def envmap_for_mitsuba(path, out_path, factor=4):
    """lancer's lat-long radiance (nearest texel, equal cells) sampled at the texel centres
    Mitsuba's envmap uses for a map factor times larger: u = i / W', v = j / (H' - 1)."""
    import mitsuba as mi
    src = np.array(mi.Bitmap(str(path)), np.float32)[..., :3]
    h, w = src.shape[:2]
    W, H = w * factor, h * factor
    u = np.arange(W) / W
    v = np.arange(H) / (H - 1)
    cols = np.minimum((u * w).astype(int), w - 1)
    rows = np.minimum((v * h).astype(int), h - 1)
    out = np.ascontiguousarray(src[rows][:, cols])
    mi.Bitmap(out).write(str(out_path))
    return str(out_path)


def _rgb(v):
    if isinstance(v, (int, float)):
        v = [float(v)] * 3
    return {"type": "rgb", "value": [float(x) for x in v]}


def _vec(v):
    return [float(x) for x in v]


def _quad_triangles(q):
    c, u, v = (np.asarray(q[k], float) for k in ("corner", "edge_u", "edge_v"))
    p = np.array([c, c + u, c + u + v, c + v])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return p, np.array([[0, 1, 2], [0, 2, 3]]), uv


def _box_triangles(b):
    lo, hi = np.asarray(b["min"], float), np.asarray(b["max"], float)
    d = hi - lo
    x, y, z = [d[0], 0, 0], [0, d[1], 0], [0, 0, d[2]]
    faces = [  # corner, edge_u, edge_v with outward normals edge_u x edge_v, as lancer's box
        ([hi[0], lo[1], lo[2]], y, z), (lo, z, y),
        ([lo[0], hi[1], lo[2]], z, x), (lo, x, z),
        ([lo[0], lo[1], hi[2]], x, y), (lo, y, x),
    ]
    ps, fs, uvs = [], [], []
    for corner, eu, ev in faces:
        p, f, uv = _quad_triangles({"corner": corner, "edge_u": eu, "edge_v": ev})
        fs.append(f + 4 * len(ps))
        ps.append(p)
        uvs.append(uv)
    return np.concatenate(ps), np.concatenate(fs), np.concatenate(uvs)


def _apply_transform(points, steps):
    if not steps:
        return points
    m = np.eye(4)
    for step in steps:
        (k, v), = step.items()
        t = np.eye(4)
        if k == "scale":
            s = [v] * 3 if isinstance(v, (int, float)) else v
            t[:3, :3] = np.diag(s)
        elif k == "translate":
            t[:3, 3] = v
        elif k == "rotate":
            ax = np.asarray(v[:3], float)
            ax /= np.linalg.norm(ax)
            a = math.radians(v[3])
            K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
            t[:3, :3] = np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K
        elif k == "matrix":
            t = np.asarray(v, float).reshape(4, 4)
        else:
            raise ValueError(f"transform step {k}")
        m = t @ m
    h = np.c_[points, np.ones(len(points))]
    return (h @ m.T)[:, :3]


def _write_ply(path, p, f, uv):
    with open(path, "wb") as out:
        header = ("ply\nformat binary_little_endian 1.0\n"
                  f"element vertex {len(p)}\nproperty float x\nproperty float y\nproperty float z\n"
                  "property float u\nproperty float v\n"
                  f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
        out.write(header.encode())
        v = np.c_[p, uv if uv is not None else np.zeros((len(p), 2))].astype("<f4")
        out.write(v.tobytes())
        for tri in f:
            out.write(struct.pack("<B3i", 3, *[int(i) for i in tri]))


class Converter:
    def __init__(self, scene, base_dir, tmpdir):
        self.scene = scene
        self.base_dir = base_dir
        self.tmpdir = tmpdir
        self.count = 0

    def texture_or_rgb(self, v):
        if isinstance(v, dict) and "texture" in v:
            t = self.scene["textures"][v["texture"]]
            if t["type"] != "checker" or t.get("space", "uv") != "uv":
                raise ValueError(f"texture {t}")
            s = float(t.get("scale", 8.0)) / 2
            import mitsuba as mi
            return {"type": "checkerboard", "color0": _rgb(t.get("color1", 0.9)), "color1": _rgb(t.get("color2", 0.1)),
                    "to_uv": mi.ScalarTransform4f().scale([s, s, 1])}
        return _rgb(v)

    def vdb_medium(self, name, m):
        """lancer's vdb medium as Mitsuba's heterogeneous medium: the density grid written as a
        dense .vol by lancer_vdb_to_vol (benchmarks/volumes/vdb_to_vol.cpp, which places the
        voxels where Mitsuba's gridvolume puts its texel centres, so that both interpolate the
        same trilinear function), sigma_t = density x scale x (sigma_a + sigma_s), albedo
        sigma_s / (sigma_a + sigma_s), the same hg. Mitsuba tracks against one global majorant
        (scale x the grid's maximum); lancer's majorant, shadow-tracking and ray-march keys
        change how it estimates, not what it converges to (ray_march is biased: refused)."""
        import sys
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "volumes"))
        import volume_scenes
        import mitsuba as mi
        for k in ("temperature_grid", "emission_grid"):
            if k in m:
                raise ValueError(f"medium {name}: {k} (emission) has no counterpart here")
        if m.get("integration", "tracking") != "tracking":
            raise ValueError(f"medium {name}: ray_march is biased; compare tracking only")
        if m.get("density_grid", "density") != "density":
            raise ValueError(f"medium {name}: only the grid 'density' is converted")
        sa = np.broadcast_to(np.asarray(m.get("sigma_a", 0.0), float), 3)
        ss = np.broadcast_to(np.asarray(m.get("sigma_s", 1.0), float), 3)
        st = sa + ss
        if not np.allclose(st, st[0]):
            raise ValueError(f"medium {name}: Mitsuba's heterogeneous sigma_t grid is grey; sigma_a + sigma_s must be")
        self.count += 1
        vol = os.path.join(self.tmpdir, f"grid{self.count}.vol")
        info = volume_scenes.grid_info(os.path.join(self.base_dir, m["file"]), vol)
        lo, hi = np.asarray(info["world_min"]), np.asarray(info["world_max"])
        box = np.eye(4)
        box[:3, :3] = np.diag(hi - lo)
        box[:3, 3] = lo
        # the medium's own transform, after the grid's (the same steps as a shape's)
        corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
        placed = _apply_transform(corners, m.get("transform"))
        steps = np.eye(4)
        steps[:3, :3] = (placed[1:] - placed[0]).T
        steps[:3, 3] = placed[0]
        to_world = steps @ box
        phase = m.get("phase", {"type": "hg", "g": 0.0})
        if phase.get("type", "hg") not in ("hg", "isotropic"):
            raise ValueError(f"medium {name}: phase {phase}")
        return {"type": "heterogeneous", "scale": float(m.get("scale", 1.0)) * float(st[0]),
                "sigma_t": {"type": "gridvolume", "filename": vol, "filter_type": "trilinear", "wrap_mode": "clamp",
                            "to_world": mi.ScalarTransform4f(to_world.tolist())},
                "albedo": _rgb((ss / st).tolist()), "phase": {"type": "hg", "g": float(phase.get("g", 0.0))}}

    def medium(self, name, m):
        if m["type"] == "vdb":
            return self.vdb_medium(name, m)
        if m["type"] != "homogeneous" or "emission" in m:
            raise ValueError(f"medium {name}: only non-emitting homogeneous media have a counterpart here")
        sa = np.broadcast_to(np.asarray(m.get("sigma_a", 0.0), float), 3)
        ss = np.broadcast_to(np.asarray(m.get("sigma_s", 0.0), float), 3)
        st = sa + ss
        albedo = np.divide(ss, st, out=np.zeros(3), where=st > 0)
        phase = m.get("phase", {"type": "hg", "g": 0.0})
        # Mitsuba reads RGB values as reflectances in [0, 1]: sigma_t goes as a colour in
        # [0, 1] times `scale`.
        scale = float(st.max()) if st.max() > 0 else 1.0
        return {"type": "homogeneous", "sigma_t": _rgb((st / scale).tolist()), "scale": scale,
                "albedo": _rgb(albedo.tolist()), "phase": {"type": "hg", "g": float(phase.get("g", 0.0))}}

    @staticmethod
    def medium_ref(name):
        return {"type": "ref", "id": f"medium_{name}"}

    def bsdf(self, m):
        t = m["type"]
        for k in ("transparency", "kr", "kt"):
            if k in m:
                raise ValueError(f"material key {k} has no Mitsuba counterpart here")
        if t == "diffuse":
            return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": self.texture_or_rgb(m.get("reflectance", 0.5))}}
        if t == "dielectric":
            return {"type": "dielectric", "int_ior": float(m.get("ior", 1.5)), "ext_ior": float(m.get("ext_ior", 1.0))}
        if t == "conductor":
            r = float(m.get("roughness", 0.0))
            inner = {"type": "conductor"} if r == 0 else {"type": "roughconductor", "distribution": "ggx",
                                                           "alpha": r, "sample_visible": True}
            if "eta" in m:
                inner["eta"] = _rgb(m["eta"])
                inner["k"] = _rgb(m["k"])
            else:
                inner["material"] = "none"
                inner["specular_reflectance"] = _rgb(m.get("reflectance", 1.0))
            return {"type": "twosided", "bsdf": inner}
        if t == "hair":
            d = {"type": "hair", "longitudinal_roughness": float(m.get("beta_m", 0.3)),
                 "azimuthal_roughness": float(m.get("beta_n", 0.3)), "scale_tilt": float(m.get("alpha", 2)),
                 "int_ior": float(m.get("eta", 1.55))}
            if "sigma_a" in m or "color" in m:
                raise ValueError("hair: only melanin concentrations are converted")
            d["eumelanin"] = float(m.get("eumelanin", 0.0 if "pheomelanin" in m else 1.3))
            d["pheomelanin"] = float(m.get("pheomelanin", 0.0))
            return d
        raise ValueError(f"material type {t} has no Mitsuba counterpart")

    def curves_file(self, o):
        """A lancer `hair` of a .strands file with radii, basis bspline, as Mitsuba's
        bsplinecurve text file: lancer's phantom end points 2 P0 - P1 written out, so that
        both renderers intersect the same uniform B-splines."""
        import struct
        if o.get("basis") != "bspline" or o.get("transform") or any(k in o for k in ("radius", "root_radius")):
            raise ValueError("hair: only untransformed bspline strands with their own radii are converted")
        data = open(os.path.join(self.base_dir, o["file"]), "rb").read()
        strands, points, flags = struct.unpack_from("<3I", data, 8)
        if data[:8] != b"LSTRAND1" or flags != 1:
            raise ValueError("hair: a .strands file with radii only")
        counts = np.frombuffer(data, "<u4", strands, 20)
        at = 20 + 4 * strands
        p = np.frombuffer(data, "<f4", 3 * points, at).reshape(-1, 3)
        r = np.frombuffer(data, "<f4", points, at + 12 * points)
        self.count += 1
        path = os.path.join(self.tmpdir, f"curves{self.count}.txt")
        with open(path, "w") as out:
            pr = np.c_[p, r]  # x, y, z, radius per point
            first = 0
            for n in counts:
                q = pr[first:first + n]
                q = np.vstack([2 * q[0] - q[1], q, 2 * q[-1] - q[-2]])
                out.write("".join(f"{x:.7g} {y:.7g} {z:.7g} {w:.7g}\n" for x, y, z, w in q) + "\n")
                first += n
        return path

    def mesh_file(self, p, f, uv):
        self.count += 1
        path = os.path.join(self.tmpdir, f"mesh{self.count}.ply")
        _write_ply(path, p, f, uv)
        return path

    def shape(self, o, bsdf, emission=None):
        t = o["type"]
        if t == "hair":
            d = {"type": "bsplinecurve", "filename": self.curves_file(o)}
            if bsdf is not None:
                d["bsdf"] = bsdf
            return d
        if t == "sphere":
            if o.get("transform"):
                raise ValueError("sphere transform")
            d = {"type": "sphere", "center": _vec(o.get("center", [0, 0, 0])), "radius": float(o.get("radius", 1))}
        else:
            if t == "quad":
                p, f, uv = _quad_triangles(o)
            elif t == "box":
                p, f, uv = _box_triangles(o)
            elif t == "mesh" and "vertices" in o:
                p = np.asarray(o["vertices"], float).reshape(-1, 3)
                f = np.asarray(o["indices"], int).reshape(-1, 3)
                uv = np.asarray(o["uvs"], float).reshape(-1, 2) if "uvs" in o else None
            else:
                raise ValueError(f"shape {t}")
            p = _apply_transform(p, o.get("transform"))
            d = {"type": "ply", "filename": self.mesh_file(p, f, uv),
                 "face_normals": o.get("shading", "phong") == "flat" or "normals" not in o}
        if bsdf is not None:
            d["bsdf"] = bsdf
        if emission is not None:
            d["emitter"] = {"type": "area", "radiance": _rgb(emission)}
        return d

    def convert(self):
        import mitsuba as mi
        s = self.scene
        cam = s["camera"]
        if cam.get("type") != "perspective" or cam.get("aperture", 0):
            raise ValueError("camera")
        film = s.get("film", {})
        integ = s.get("integrator", {})
        if integ.get("type") != "path":
            raise ValueError("integrator: only path has a Mitsuba counterpart")
        media = s.get("media", {})
        rfilter = {"type": "box"} if film.get("filter", "box") == "box" else {"type": "gaussian", "stddev": 0.5}
        out = {
            "type": "scene",
            # volpath also for null surfaces alone: path counts a null BSDF as a bounce
            "integrator": {"type": "volpath" if media or any(o.get("material") == "null" for o in s.get("objects", []))
                           else "path", "max_depth": int(integ.get("max_depth", 8)),
                           "rr_depth": 3},
            "sensor": {
                "type": "perspective", "fov": float(cam.get("fov", 40)), "fov_axis": "smaller",
                "to_world": mi.ScalarTransform4f().look_at(origin=_vec(cam["position"]), target=_vec(cam["look_at"]),
                                                           up=_vec(cam.get("up", [0, 1, 0]))),
                "sampler": {"type": "independent", "sample_count": int(film.get("spp", 16)), "seed": int(film.get("seed", 0))},
                "film": {"type": "hdrfilm", "width": int(film.get("width", 512)), "height": int(film.get("height", 512)),
                         "rfilter": rfilter, "pixel_format": "rgb"},
            },
        }
        for name, m in media.items():
            out[f"medium_{name}"] = self.medium(name, m)
        if "medium" in cam:
            out["sensor"]["medium"] = self.medium_ref(cam["medium"])
        materials = {name: m for name, m in s.get("materials", {}).items()}
        has_env = False
        for i, light in enumerate(s.get("lights", [])):
            t = light["type"]
            key = f"light{i}"
            if t == "point":
                out[key] = {"type": "point", "position": _vec(light["position"]), "intensity": _rgb(light["intensity"])}
            elif t == "directional":
                out[key] = {"type": "directional", "direction": _vec(light["direction"]), "irradiance": _rgb(light["intensity"])}
            elif t == "area":
                if light.get("two_sided"):
                    raise ValueError("two-sided area light")
                out[key] = self.shape(light["shape"], {"type": "diffuse", "reflectance": _rgb(0)}, light["radiance"])
            elif t == "environment":
                has_env = True
                scale = float(light.get("scale", 1.0))
                if "file" in light:
                    self.count += 1
                    resampled = envmap_for_mitsuba(os.path.join(self.base_dir, light["file"]),
                                                   os.path.join(self.tmpdir, f"env{self.count}.exr"))
                    out[key] = {"type": "envmap", "filename": resampled, "scale": scale,
                                "to_world": mi.ScalarTransform4f().rotate([0, 1, 0], float(light.get("rotate", 0)))}
                else:
                    rad = light["radiance"]
                    rad = [rad] * 3 if isinstance(rad, (int, float)) else rad
                    out[key] = {"type": "constant", "radiance": _rgb([scale * x for x in rad])}
            else:
                raise ValueError(f"light type {t} has no Mitsuba counterpart")
        bg = s.get("background", 0)
        bg = [bg] * 3 if isinstance(bg, (int, float)) else bg
        if not has_env and any(bg):
            out["background"] = {"type": "constant", "radiance": _rgb(bg)}
        for i, o in enumerate(s.get("objects", [])):
            if o.get("material") == "null":
                d = self.shape(o, {"type": "null"})
            else:
                m = materials[o["material"]] if "material" in o else {"type": "diffuse", "reflectance": 0.5}
                emission = m.get("emission")
                d = self.shape(o, self.bsdf(m), emission if emission and any(np.atleast_1d(emission)) else None)
            for side in ("interior", "exterior"):
                if side in o:
                    d[side] = self.medium_ref(o[side])
            out[f"object{i}"] = d
        return out


def to_mitsuba(scene, base_dir, tmpdir):
    """The Mitsuba dict of a lancer scene dict; meshes are written as PLY files into tmpdir."""
    return Converter(scene, base_dir, tmpdir).convert()
