"""Effects declared by the parts (core/effects, core/analysis): the report keeps every
entry it had when the analysis was a fixed list, in the same order and with the same
decisions, and adds `media`; the analysis names no integrator, so its decisions follow
what each integrator declares it handles."""
import lancer

from render_helpers import effect

# The entries of every report, after one shadow_rays entry per light.
ENTRIES = ["direct_lighting", "area_light_sampling", "ambient", "refraction", "reflection", "transparency",
           "transparent_shadows", "textures", "bump_mapping", "alpha_cutouts", "ray_differentials", "emission",
           "gouraud_vertex_lighting", "environment", "next_event_estimation", "indirect_lighting",
           "russian_roulette", "depth_of_field", "media"]

# (name, runs) of scenes/whitted.json and scenes/cornell.json as the fixed analysis of
# commit 8d76175 decided them (lancer info), plus media.
WHITTED = {"direct_lighting": True, "area_light_sampling": False, "ambient": True, "refraction": True,
           "reflection": True, "transparency": False, "transparent_shadows": False, "textures": True,
           "bump_mapping": False, "alpha_cutouts": False, "ray_differentials": False, "emission": False,
           "gouraud_vertex_lighting": False, "environment": False, "next_event_estimation": False,
           "indirect_lighting": False, "russian_roulette": False, "depth_of_field": False, "media": False}
CORNELL = dict(WHITTED, ambient=False, refraction=False, reflection=False, textures=False, area_light_sampling=True,
               emission=True, next_event_estimation=True, indirect_lighting=True, russian_roulette=True)


def names(info):
    return [e["name"] for e in info["effects"]]


def test_whitted_scene_keeps_every_entry_and_decision(repo_root):
    info = lancer.load(str(repo_root / "scenes" / "whitted.json")).info()
    assert names(info) == ["shadow_rays lights[0] (ambient)", "shadow_rays lights[1] (point 'key')"] + ENTRIES
    assert {e["name"]: e["runs"] for e in info["effects"][2:]} == WHITTED
    assert effect(info, "media")["why"] == "no medium in the scene"


def test_cornell_scene_keeps_every_entry_and_decision(repo_root):
    info = lancer.load(str(repo_root / "scenes" / "cornell.json")).info()
    assert names(info)[1:] == ENTRIES
    assert {e["name"]: e["runs"] for e in info["effects"][1:]} == CORNELL


def test_dielectric_declares_its_own_lobes_without_kr_or_kt():
    """A dielectric has no kr or kt keys; it requests reflection and refraction itself."""
    s = {"integrator": {"type": "whitted", "max_depth": 3},
         "materials": {"g": {"type": "dielectric", "ior": 1.5}},
         "objects": [{"type": "sphere", "material": "g"}]}
    info = lancer.load(s).info()
    assert effect(info, "refraction") == {"name": "refraction", "runs": True, "why": "Fresnel refraction in 'g'"}
    assert effect(info, "reflection")["runs"] is True
    # Control: with one segment there is nothing after the camera ray.
    s["integrator"]["max_depth"] = 1
    info = lancer.load(s).info()
    assert effect(info, "refraction")["runs"] is False
    assert effect(info, "refraction")["why"] == "max_depth 1 leaves no segment after the camera ray"


def test_aov_integrator_blocks_every_lighting_effect():
    s = {"integrator": {"type": "aov"}, "objects": [{"type": "sphere"}],
         "lights": [{"type": "point", "position": [0, 2, 0], "intensity": 1}]}
    info = lancer.load(s).info()
    assert effect(info, "direct_lighting")["runs"] is False
    assert effect(info, "direct_lighting")["why"] == "the 'aov' integrator traces camera rays only"
    assert effect(info, "shadow_rays lights[0]")["runs"] is False
