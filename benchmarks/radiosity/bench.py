"""Radiosity: the solvers and form-factor methods of the plugin radiosity against a converged
path-traced reference of the same Cornell box (benchmarks/radiosity/README.md).

    .venv/bin/python benchmarks/radiosity/bench.py [--quick] [--size 128] [--spp 64]
        [--ref-spp 2048] [--ref-chunks 4] [--max-seconds 180] [--parts sizes,ff,hier,prog,checks]
        [--cache DIR] [--no-retry]

Scene: scenes/cornell_radiosity.json (the Cornell box, 16 patches with the light, integrator
radiosity) at --size^2 (default 128) with the pass replaced by the configuration measured,
baked per vertex (the shipped scene's light map is measured once, in `checks`); every run
is the CLI (build/bin/lancer render, 2 threads) in its own process with a fresh empty
LANCER_CACHE_DIR, so that the bake is computed, never read from the cache.

  reference  scenes/cornell.json (the same box) with integrator path, max_depth 100, at the
             same size: --ref-chunks renders of --ref-spp spp with seeds 1.. (kept in --cache,
             default $TMPDIR/lancer-radiosity-bench, and re-rendered when missing); its noise
             (the variance of the chunks' mean) is subtracted from every MSE;
  sizes      uniform element_size 43, 22, 11 (1,520, 6,080, 24,320 elements) for
             gauss_seidel and progressive with hemicube and rays form factors (progressive
             to its tolerance, max_iterations 200000, and with its default 1000 shots) and
             hierarchical (which refines from that start); a run whose time, predicted from
             the same method at the size below (elements^2 for a matrix or a converged
             progressive solve, elements for a fixed number of shots), is above
             --max-seconds is skipped with the prediction printed, and so is gauss_seidel
             where its matrix is above the plugin's 2 GiB;
  ff         each form-factor method at several resolutions, under gauss_seidel (the exact
             solve of the matrix the method gives): hemicube_resolution 32, 64, 128, 256 at
             1,520 and 6,080 elements, rays 4, 16, 64 at 1,520 (4 at 6,080); hierarchical
             with rays 4, 16, 64 per link at its defaults;
  hier       hierarchical with its defaults (about 10k elements), a lower link_tolerance, and
             settings that land near 100k elements (adaptively: min_element_size 4, with rays 4
             and 16, and link_tolerance 0.0005 with min_element_size 3; and a uniform start of
             element_size 5.5);
  prog       progressive refinement after 1000, 2000, 3000 and 4500 shots and to its tolerance
             at 1,520 elements: the image it gives along the way, ambient term included;
  checks     the same bake at 4 spp (the anti-aliasing noise of the image) and with the
             shipped scene's light map.

Errors are over the pixels that do not see the light (the light's own pixels, radiance > 1,
and their neighbours, are masked: both renderers show its emission exactly, and its edges
are anti-aliasing noise, 10x the error otherwise): RMSE of R, G, B (reference noise
subtracted) and the relative difference of each channel's mean. Time is the pass's wall
time from the report (passes[0].seconds: meshing, form factors, solve and bake), split as
the report splits it. Every row also gives the process's CPU over its wall time (cores
used of 2) and the CPU the other processes of the machine took meanwhile (from /proc/stat,
in cores): the machine is shared. Rows measured while others took more than --busy cores
are measured again at the end (--no-retry: not) and the quieter measurement is kept.

Prints tables, ratios and the two targets of the issue, writes radiosity_error_vs_time.png
next to this file (log-log, error against pass seconds) and, last, one JSON line.
Benchmarks print figures; nothing here asserts a time.
"""
import argparse
import copy
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from machine_load import children_cpu, proc_busy_seconds  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
SCENE = REPO / "scenes" / "cornell_radiosity.json"
PATH_SCENE = REPO / "scenes" / "cornell.json"
MAX_MATRIX_BYTES = 2 << 30  # radiosity_pass.cpp kMaxMatrixBytes


def build_dir():
    return pathlib.Path(os.environ.get("LANCER_BUILD_DIR", REPO / "build")).resolve()


def read_rgb(path):
    try:
        import OpenImageIO as oiio
        buf = oiio.ImageBuf(str(path))
        names = list(buf.spec().channelnames)
        px = buf.get_pixels(oiio.FLOAT)
        return np.ascontiguousarray(px[..., [names.index(c) for c in "RGB"]], np.float64)
    except ImportError:
        sys.path.insert(0, str(build_dir() / "python"))
        import lancer
        return np.asarray(lancer.read_image(str(path), ["R", "G", "B"]), np.float64)


def run_cli(scene, name, spp, work, timeout):
    """Renders scene (a dict) with the CLI and a fresh empty cache; returns (image, report, meter)."""
    scene_path = work / f"{name}.json"
    scene_path.write_text(json.dumps(scene, indent=1))
    exr, rep = work / f"{name}.exr", work / f"{name}.report.json"
    for p in (exr, rep):
        p.unlink(missing_ok=True)
    cache = tempfile.mkdtemp(prefix="lancer-cache-")
    env = dict(os.environ, LANCER_CACHE_DIR=cache)
    cmd = [str(build_dir() / "bin" / "lancer"), "render", str(scene_path), "-o", str(exr), "--report", str(rep),
           "--spp", str(spp), "--threads", "2"]
    load, busy0, cpu0, t0 = os.getloadavg()[0], proc_busy_seconds(), children_cpu(), time.monotonic()
    try:
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    wall = time.monotonic() - t0
    cpu = children_cpu() - cpu0
    others = max(0.0, (proc_busy_seconds() - busy0 - cpu) / wall)
    if r.returncode != 0:
        raise RuntimeError(f"{name}: lancer failed: {r.stderr.strip()[-2000:]}")
    report = json.loads(rep.read_text())
    meter = {"wall": wall, "cores": cpu / wall, "others": others, "load": load}
    return read_rgb(exr), report, meter


# --- the reference -------------------------------------------------------------------
def reference(args, cache, work):
    npy = cache / f"path_ref_{args.size}_{args.ref_chunks}x{args.ref_spp}.npy"
    var_npy, info = npy.with_suffix(".var.npy"), npy.with_suffix(".json")
    if npy.exists() and var_npy.exists() and info.exists():
        meta = json.loads(info.read_text())
        print(f"reference: cached {npy} (path, max_depth 100, {args.ref_chunks} x {args.ref_spp} spp, "
              f"rendered in {meta['seconds']:.1f} s)", flush=True)
        return np.load(npy), np.load(var_npy), meta
    scene = json.loads(PATH_SCENE.read_text())
    scene["film"].update({"width": args.size, "height": args.size, "aovs": []})
    scene["integrator"] = {"type": "path", "max_depth": 100}
    images, seconds, loads, others = [], 0.0, [], []
    for k in range(args.ref_chunks):
        scene["film"]["seed"] = 1 + k
        img, report, meter = run_cli(scene, f"path_ref_{k}", args.ref_spp, work, timeout=3600)
        images.append(img)
        seconds += report["phases_seconds"]["render"]
        loads.append(meter["load"])
        others.append(meter["others"])
    stack = np.stack(images)
    ref = stack.mean(0)
    var = stack.var(0, ddof=1) / len(images)
    meta = {"seconds": seconds, "load": max(loads), "others": max(others)}
    np.save(npy, ref)
    np.save(var_npy, var)
    info.write_text(json.dumps(meta))
    print(f"reference: path, max_depth 100, {args.ref_chunks} x {args.ref_spp} spp at {args.size}^2: "
          f"{seconds:.1f} s of rendering (load {max(loads):.2f}, others {max(others):.2f} cores); kept in {npy}",
          flush=True)
    return ref, var, meta


def light_mask(ref):
    """Pixels to leave out: those that see the light (any channel above 1) and their 4 neighbours."""
    m = ref.max(-1) > 1.0
    d = m.copy()
    d[1:] |= m[:-1]
    d[:-1] |= m[1:]
    d[:, 1:] |= m[:, :-1]
    d[:, :-1] |= m[:, 1:]
    return d


def errors(img, ref, var, keep):
    diff = (img - ref)[keep]
    mse = float(np.mean(diff ** 2) - np.mean(var[keep]))
    mean = img[keep].mean(0) / ref[keep].mean(0) - 1
    return {"rmse": float(np.sqrt(max(mse, 0.0))), "mean_rel": [float(x) for x in mean],
            "rmse_all_pixels": float(np.sqrt(np.mean((img - ref) ** 2)))}


# --- the configurations ----------------------------------------------------------------
METHODS = {
    # method: (pass keys, predicted time exponent in elements)
    "gauss_seidel hemicube": ({"solver": "gauss_seidel", "form_factors": "hemicube"}, 2),
    "gauss_seidel rays": ({"solver": "gauss_seidel", "form_factors": "rays"}, 2),
    "progressive hemicube": ({"solver": "progressive", "form_factors": "hemicube", "max_iterations": 200000}, 2),
    "progressive rays": ({"solver": "progressive", "form_factors": "rays", "max_iterations": 200000}, 2),
    "progressive hemicube, 1000 shots": ({"solver": "progressive", "form_factors": "hemicube"}, 1),
    "progressive rays, 1000 shots": ({"solver": "progressive", "form_factors": "rays"}, 1),
    "hierarchical": ({"solver": "hierarchical"}, None),
}


DEFAULTS = {"form_factors": "rays", "hemicube_resolution": 128, "rays": 16, "element_size": 0, "tolerance": 1e-3,
            "max_iterations": 1000, "link_tolerance": 0.002, "min_element_size": 0, "refinements": 3}


def norm(keys):
    """The pass keys without those at the plugin's defaults (radiosity_pass.cpp)."""
    return {k: v for k, v in keys.items() if DEFAULTS.get(k, object()) != v}


def scene_with(base, size, keys, bake="vertex"):
    s = copy.deepcopy(base)
    s["film"].update({"width": size, "height": size, "aovs": []})
    p = {"type": "radiosity"}
    p.update(keys)
    if bake == "vertex":
        p["bake"] = "vertex"
    else:
        p.update(bake)
    s["passes"] = [p]
    return s


class Bench:
    def __init__(self, args, ref, var, work):
        self.args, self.ref, self.var, self.work = args, ref, var, work
        self.keep = ~light_mask(ref)
        self.base = json.loads(SCENE.read_text())
        self.rows, self.skipped = [], []
        self.counts = {}

    def elements_at(self, element_size):
        """The uniform mesh's element count (one progressive shot: cheap)."""
        if element_size not in self.counts:
            s = scene_with(self.base, 16, {"solver": "progressive", "form_factors": "hemicube",
                                           "hemicube_resolution": 8, "max_iterations": 1,
                                           "element_size": element_size})
            _, report, _ = run_cli(s, "count", 1, self.work, timeout=600)
            self.counts[element_size] = report["passes"][0]["result"]["elements"]
        return self.counts[element_size]

    def measure(self, group, series, label, keys, spp=None, bake="vertex"):
        for r in self.rows:  # the same configuration measured already: the same row
            if norm(r["keys"]) == norm(keys) and r["spp"] == (spp or self.args.spp) and r["bake"] == bake:
                print(f"  {label:44s} (the run '{r['label']}' above)", flush=True)
                row = dict(r, group=group, series=series, label=label, same_as=r["label"])
                self.rows.append(row)
                return row
        row = self._run(group, series, label, keys, spp or self.args.spp, bake)
        self.rows.append(row)
        print("  " + self.line(row), flush=True)
        return row

    def _run(self, group, series, label, keys, spp, bake):
        scene = scene_with(self.base, self.args.size, keys, bake)
        name = "run_" + "".join(c if c.isalnum() else "_" for c in label)[:60]
        try:
            img, report, meter = run_cli(scene, name, spp, self.work, timeout=self.args.timeout)
        except subprocess.TimeoutExpired:
            return {"group": group, "series": series, "label": label, "keys": keys, "spp": spp, "bake": bake,
                    "timed_out": self.args.timeout}
        p = report["passes"][0]
        if p.get("reused"):
            print(f"  WARNING: {label}: the pass was read from the cache", flush=True)
        res = p["result"]
        row = {"group": group, "series": series, "label": label, "keys": keys, "spp": spp, "bake": bake,
               "pass_seconds": p["seconds"], "reused": p.get("reused", False), "result": res,
               "elements": res["elements"], "links": res.get("links", res.get("form_factors_nonzero")),
               "residual": res.get("residual"), "unshot_fraction": res.get("unshot_fraction"),
               "iterations": res["iterations"], "converged": res["converged"]}
        row.update({f"{k}_seconds": v for k, v in res["seconds"].items()})
        row.update(meter)
        row.update(errors(img, self.ref, self.var, self.keep))
        return row

    def skip(self, group, series, label, why):
        print(f"  {label:44s} SKIPPED: {why}", flush=True)
        self.skipped.append({"group": group, "series": series, "label": label, "why": why})

    @staticmethod
    def line(r):
        if "timed_out" in r:
            return f"{r['label']:44s} TIMED OUT after {r['timed_out']} s"
        conv = (f"res {r['residual']:.1e}" if r["residual"] is not None else f"unshot {r['unshot_fraction']:.1e}")
        mean = ",".join(f"{100 * x:+.2f}" for x in r["mean_rel"])
        return (f"{r['label']:44s} {r['elements']:7d} el {r['links']:10d} lk {r['pass_seconds']:8.2f} s "
                f"(ff {r['form_factors_seconds']:7.2f} solve {r['solve_seconds']:6.2f}) it {r['iterations']:6d} "
                f"{conv}{'' if r['converged'] else '!'}  RMSE {r['rmse']:.5f}  mean {mean}%  "
                f"[cores {r['cores']:.2f}, others {r['others']:.2f}, load {r['load']:.2f}]")

    # ---------------------------------------------------------------------------------
    def sizes(self, sizes, methods):
        print(f"\n== elements: uniform element_size {sizes}, every solver ==", flush=True)
        last = {}
        for es in sizes:
            n = self.elements_at(es)
            print(f" element_size {es}: {n} elements", flush=True)
            for m in methods:
                keys, exponent = METHODS[m]
                keys = dict(keys, element_size=es)
                label = f"{m} @{es}"
                if keys["solver"] == "gauss_seidel" and n * n * 4 > MAX_MATRIX_BYTES:
                    self.skip("sizes", m, label, f"the {n} x {n} matrix ({n * n * 4 >> 20} MB) is above the plugin's "
                                                f"{MAX_MATRIX_BYTES >> 20} MB (it refuses it)"
                              + (f"; predicted {last[m][1] * (n / last[m][0]) ** exponent:.0f} s" if m in last else ""))
                    continue
                if exponent and m in last:
                    n0, t0 = last[m]
                    predicted = t0 * (n / n0) ** exponent
                    if predicted > self.args.max_seconds:
                        self.skip("sizes", m, label, f"predicted {predicted:.0f} s > {self.args.max_seconds:.0f} s "
                                                    f"({t0:.1f} s at {n0} elements x ({n}/{n0})^{exponent})")
                        last[m] = (n, predicted)
                        continue
                r = self.measure("sizes", m, label, keys)
                if "pass_seconds" in r:
                    last[m] = (r["elements"], r["pass_seconds"])
                else:
                    last[m] = (n, float("inf"))

    def ff(self, quick):
        print("\n== form factors: resolution and rays, under gauss_seidel (and hierarchical rays per link) ==",
              flush=True)
        res_list = [32, 128] if quick else [32, 64, 128, 256]
        rays_list = [4, 16] if quick else [4, 16, 64]
        sizes = [43] if quick else [43, 22]
        for es in sizes:
            n = self.elements_at(es)
            for res in res_list:
                self.measure("ff", f"gauss_seidel hemicube, {n} el", f"gauss_seidel hemicube {res} @{es}",
                             {"solver": "gauss_seidel", "form_factors": "hemicube", "hemicube_resolution": res,
                              "element_size": es})
            for rays in (rays_list if es == 43 else [4]):
                keys = {"solver": "gauss_seidel", "form_factors": "rays", "element_size": es}
                if rays != 16:
                    keys["rays"] = rays
                self.measure("ff", f"gauss_seidel rays, {n} el", f"gauss_seidel rays {rays} @{es}", keys)
        for rays in rays_list:
            keys = {"solver": "hierarchical"}
            if rays != 16:
                keys["rays"] = rays
            self.measure("ff", "hierarchical rays per link", f"hierarchical rays {rays}", keys)

    def hier(self, quick):
        print("\n== hierarchical: its defaults (~10k), link_tolerance, ~100k elements ==", flush=True)
        self.measure("hier", "hierarchical settings", "hierarchical defaults", {"solver": "hierarchical"})
        if not quick:
            self.measure("hier", "hierarchical settings", "hierarchical link_tolerance 0.0005",
                         {"solver": "hierarchical", "link_tolerance": 0.0005})
            self.measure("hier", "hierarchical ~100k", "hierarchical min_element_size 4, rays 4",
                         {"solver": "hierarchical", "min_element_size": 4, "rays": 4})
            self.measure("hier", "hierarchical ~100k", "hierarchical min_element_size 4",
                         {"solver": "hierarchical", "min_element_size": 4})
            self.measure("hier", "hierarchical ~100k", "hierarchical link_tolerance 0.0005, min_element_size 3",
                         {"solver": "hierarchical", "link_tolerance": 0.0005, "min_element_size": 3})
        self.measure("hier", "hierarchical uniform start", "hierarchical element_size 5.5",
                     {"solver": "hierarchical", "element_size": 5.5})
        self.measure("hier", "hierarchical uniform start", "hierarchical element_size 5.5, rays 4",
                     {"solver": "hierarchical", "element_size": 5.5, "rays": 4})

    def prog(self, quick):
        print("\n== progressive: the image after 1000 to all shots (1,520 elements; the ambient term on top) ==",
              flush=True)
        for shots in ([1000, 3000] if quick else [1000, 2000, 3000, 4500, 200000]):
            for ff in ("hemicube", "rays"):
                if ff == "rays" and (quick or shots > 4500):
                    continue
                keys = {"solver": "progressive", "form_factors": ff, "element_size": 43}
                if shots != 1000:
                    keys["max_iterations"] = shots
                self.measure("prog", f"progressive {ff} by shots, 1520 el",
                             f"progressive {ff} {shots if shots < 200000 else 'all'} shots @43", keys)

    def checks(self):
        print("\n== checks: anti-aliasing at 4 spp, the shipped light map ==", flush=True)
        self.measure("checks", "checks", "hierarchical defaults, 4 spp", {"solver": "hierarchical"}, spp=4)
        lm = dict(json.loads(SCENE.read_text())["passes"][0])
        lm.pop("type")
        bake = {"bake": lm.pop("bake"), "lightmap": lm.pop("lightmap")}
        self.measure("checks", "checks", "hierarchical, shipped scene (light map)", lm, bake=bake)
        self.measure("checks", "checks", "gauss_seidel hemicube @43, light map",
                     {"solver": "gauss_seidel", "form_factors": "hemicube", "element_size": 43},
                     bake={"bake": "lightmap", "lightmap": {"width": 1024}})

    def retry_busy(self):
        busy = [i for i, r in enumerate(self.rows) if "pass_seconds" in r and "same_as" not in r
                and r["others"] > self.args.busy and r["pass_seconds"] < 150]
        budget, kept = self.args.retry_seconds, []
        for i in sorted(busy, key=lambda i: -self.rows[i]["others"]):  # the busiest first, within the budget
            if self.rows[i]["pass_seconds"] <= budget:
                budget -= self.rows[i]["pass_seconds"]
                kept.append(i)
        busy = sorted(kept)
        if not busy:
            print(f"\nno row was measured while other processes took more than {self.args.busy} cores", flush=True)
            return
        print(f"\n== again: {len(busy)} rows measured while other processes took more than {self.args.busy} cores ==",
              flush=True)
        for i in busy:
            old = self.rows[i]
            new = self._run(old["group"], old["series"], old["label"], old["keys"], old["spp"], old["bake"])
            if "pass_seconds" not in new:
                continue
            keepnew = new["others"] < old["others"]
            print(f"  {self.line(new)}  (was {old['pass_seconds']:.2f} s, others {old['others']:.2f}: "
                  f"{'kept the new' if keepnew else 'kept the old'})", flush=True)
            if keepnew:
                new["remeasured"] = True
                self.rows[i] = new
                for j, r in enumerate(self.rows):  # rows that pointed at it
                    if r.get("same_as") == old["label"]:
                        self.rows[j] = dict(new, group=r["group"], series=r["series"], label=r["label"],
                                            same_as=old["label"])


# --- summaries --------------------------------------------------------------------------
def tables(bench, ref_mean):
    rows = [r for r in bench.rows if "pass_seconds" in r]
    print(f"\n== summary (reference mean over the unmasked pixels {np.round(ref_mean, 4).tolist()}; "
          f"RMSE in the image's units) ==")
    print(f"{'run':44s} {'elements':>8s} {'links':>10s} {'pass s':>8s} {'ff s':>8s} {'solve s':>8s} "
          f"{'residual':>9s} {'RMSE':>8s} {'mean R,G,B %':>20s} {'x fastest':>9s} {'x best RMSE':>11s}")
    groups = {}
    for r in rows:
        groups.setdefault((r["group"], r["keys"].get("element_size") if r["group"] == "sizes" else None), []).append(r)
    for key, rs in groups.items():
        fastest = min(x["pass_seconds"] for x in rs)
        best = min(x["rmse"] for x in rs) or 1e-12
        title = f"{key[0]}" + (f", element_size {key[1]} ({rs[0]['elements']} elements)" if key[1] else "")
        print(f"-- {title}")
        for r in rs:
            conv = r["residual"] if r["residual"] is not None else r["unshot_fraction"]
            tag = "" if r["residual"] is not None else "u"
            print(f"{r['label']:44s} {r['elements']:8d} {r['links']:10d} {r['pass_seconds']:8.2f} "
                  f"{r['form_factors_seconds']:8.2f} {r['solve_seconds']:8.2f} {conv:8.1e}{tag or ' '} "
                  f"{r['rmse']:8.5f} {','.join(f'{100 * x:+.2f}' for x in r['mean_rel']):>20s} "
                  f"{r['pass_seconds'] / fastest:8.2f}x {r['rmse'] / best:10.2f}x")
    print("(residual: the solver's own; 'u': progressive's unshot fraction; x fastest: pass time over the "
          "fastest of its block; x best RMSE: RMSE over the block's lowest)")
    for s in bench.skipped:
        print(f"skipped: {s['label']}: {s['why']}")


def fmt_mean(r):
    return ",".join(f"{100 * x:+.2f}" for x in r["mean_rel"])


def targets(bench):
    # Every measured configuration once (a row that points at an earlier run carries its label too).
    rows, seen = [], {}
    for r in bench.rows:
        if "pass_seconds" not in r:
            continue
        key = (json.dumps(norm(r["keys"]), sort_keys=True), r["spp"], json.dumps(r["bake"]))
        if key in seen:
            seen[key]["aka"] = seen[key].get("aka", []) + [r["label"]]
            continue
        seen[key] = dict(r)
        rows.append(seen[key])
    name = lambda r: r["label"] + (f" (= {', '.join(r['aka'])})" if r.get("aka") else "")
    print("\n== targets ==")
    near10k = [r for r in rows if 8000 <= r["elements"] <= 12500 and r["spp"] == bench.args.spp]
    ok = [r for r in near10k if r["residual"] is not None and r["residual"] < 0.01]
    print("target 1: 10k patches, form factors included, to residual < 1% in under 10 s")
    if not ok:
        print("  no run with 8k-12.5k elements and a residual")
    else:
        for r in sorted(ok, key=lambda r: r["pass_seconds"]):
            print(f"  {name(r)}: {r['elements']} elements, {r['links']} links, pass {r['pass_seconds']:.2f} s "
                  f"(form factors {r['form_factors_seconds']:.2f} s, solve {r['solve_seconds']:.2f} s), residual "
                  f"{r['residual']:.1e} (the solver's own), RMSE {r['rmse']:.5f}, mean {fmt_mean(r)}%")
        # The headline: the solver's defaults when they are among them (a faster setting with a
        # worse image is listed above, not chosen), else the fastest.
        best = next((r for r in ok if "hierarchical defaults" in [r["label"]] + r.get("aka", [])),
                    min(ok, key=lambda r: r["pass_seconds"]))
        print(f"  -> {'MET' if best['pass_seconds'] < 10 else 'NOT MET'} by {name(best)}: {best['elements']} elements "
              f"in {best['pass_seconds']:.2f} s (form factors {best['form_factors_seconds']:.2f} s), residual "
              f"{best['residual']:.1e}"
              + (" (hierarchical: the change of its last gather, i.e. the residual under its own link operator, "
                 "not the full matrix's)" if best["keys"].get("solver") == "hierarchical" else "")
              + f"; against the path reference RMSE {best['rmse']:.5f}, mean {fmt_mean(best)}%")
    print("target 2: the hierarchical solver at 100k elements in under 60 s")
    big = [r for r in rows if r["keys"].get("solver") == "hierarchical" and r["elements"] >= 50000]
    for r in sorted(big, key=lambda r: -r["elements"]):
        print(f"  {name(r)}: {r['elements']} elements, {r['links']} links, pass {r['pass_seconds']:.2f} s "
              f"(form factors {r['form_factors_seconds']:.2f} s, solve {r['solve_seconds']:.2f} s), RMSE "
              f"{r['rmse']:.5f}, mean {fmt_mean(r)}%: {'under' if r['pass_seconds'] < 60 else 'over'} 60 s")
    adaptive = [r for r in big if "element_size" not in r["keys"]]
    uniform = [r for r in big if "element_size" in r["keys"]]
    if adaptive:
        a = max(adaptive, key=lambda r: r["elements"])
        fast = [r for r in adaptive if r["pass_seconds"] < 60]
        print(f"  -> adaptive refinement (link_tolerance, min_element_size): at most {a['elements']} elements, "
              f"in {a['pass_seconds']:.2f} s"
              + (f"; under 60 s at most {max(r['elements'] for r in fast)} elements" if fast else "; none under 60 s"))
    if uniform:
        u = max(uniform, key=lambda r: r["elements"])
        print(f"  -> uniform start (element_size): {u['elements']} elements in {u['pass_seconds']:.2f} s, with "
              f"{u['links']} links (the links of the ~10k solution: the leaves below a link take its value)")


def plot(bench, args):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing (.venv/bin/pip install -r python/requirements-bench.txt): no plot")
        return
    rows = [r for r in bench.rows if "pass_seconds" in r and r["group"] != "checks"]
    fig, axes = plt.subplots(2, 2, figsize=(14, 11.5))
    columns = [("solvers: uniform element_size 43, 22, 11 (labels: elements); hierarchical settings",
                ("sizes", "hier")),
               ("form factors (labels: hemicube resolution, rays) and progressive by shots", ("ff", "prog"))]
    cmap = plt.get_cmap("tab10")
    for c, (title, groups) in enumerate(columns):
        sub = [r for r in rows if r["group"] in groups]
        series = list(dict.fromkeys(r["series"] for r in sub))
        for k, s in enumerate(series):
            pts = sorted((r for r in sub if r["series"] == s), key=lambda r: r["pass_seconds"])
            group = pts[0]["group"]
            marker = "o" if "hemicube" in s else ("s" if "rays" in s and "hier" not in s else "^")
            if group == "hier":
                marker = "D"
            style = {"sizes": "-.", "hier": "none"}.get(group, "--") if "1000 shots" in s or group != "sizes" else "-"
            color = cmap(k % 10)
            for row, y in enumerate(("rmse", "mean")):
                ax = axes[row, c]
                ys = [r["rmse"] if y == "rmse" else 100 * np.mean(np.abs(r["mean_rel"])) for r in pts]
                ax.plot([r["pass_seconds"] for r in pts], ys, marker=marker, linestyle=style, color=color,
                        label=s if row == 0 else None, ms=5)
                for r, v in zip(pts, ys):
                    if r["group"] == "prog":
                        shots = r["keys"].get("max_iterations", 1000)
                        tag = "all" if shots >= 200000 else str(shots)
                    elif r["group"] == "ff":
                        tag = str(r["keys"].get("hemicube_resolution" if "hemicube" in s else "rays",
                                                128 if "hemicube" in s else 16))
                    elif r["group"] == "hier":
                        tag = r["label"].replace("hierarchical ", "").replace("element_size", "es").replace(
                            "min_element_size", "min").replace("link_tolerance", "lt") + f" {r['elements'] / 1000:.0f}k"
                    else:
                        tag = f"{r['elements'] / 1000:.1f}k"
                    ax.annotate(tag, (r["pass_seconds"], v), fontsize=6, xytext=(3, 2), textcoords="offset points",
                                color=color)
        axes[0, c].set_title(title, fontsize=9)
        axes[1, c].legend(handles=axes[0, c].get_legend_handles_labels()[0], fontsize=7.5, loc="upper center",
                          bbox_to_anchor=(0.5, -0.1), ncol=2)
    for c in range(2):
        for row, name in enumerate(("RMSE against the path reference (light masked)",
                                    "|relative difference of the image mean| (%, mean of R, G, B)")):
            ax = axes[row, c]
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("pass seconds (mesh, form factors, solve, bake; 2 threads)")
            ax.set_ylabel(name)
            ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"radiosity, Cornell box {args.size}^2 ({args.spp} spp): error against pass time "
                 f"(reference: path, max_depth 100, {args.ref_chunks} x {args.ref_spp} spp)")
    fig.tight_layout()
    path = HERE / "radiosity_error_vs_time.png"
    fig.savefig(path, dpi=100)
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a short run (~3 min): fewer sizes and resolutions")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--spp", type=int, default=64, help="spp of the radiosity images (the image time is small)")
    ap.add_argument("--ref-spp", type=int, default=None, help="spp of each reference chunk (2048; --quick 256)")
    ap.add_argument("--ref-chunks", type=int, default=None, help="reference chunks (4; --quick 2)")
    ap.add_argument("--max-seconds", type=float, default=None, help="skip runs predicted above it (180; --quick 20)")
    ap.add_argument("--timeout", type=float, default=600, help="a run is stopped after this many seconds")
    ap.add_argument("--busy", type=float, default=0.5, help="others' cores above which a row is measured again")
    ap.add_argument("--no-retry", action="store_true")
    ap.add_argument("--retry-seconds", type=float, default=300, help="pass seconds the re-measurements may take")
    ap.add_argument("--parts", default="sizes,ff,hier,prog,checks")
    ap.add_argument("--cache", default=str(pathlib.Path(tempfile.gettempdir()) / "lancer-radiosity-bench"))
    args = ap.parse_args()
    args.ref_spp = args.ref_spp or (256 if args.quick else 2048)
    args.ref_chunks = args.ref_chunks or (2 if args.quick else 4)
    args.max_seconds = args.max_seconds or (20 if args.quick else 180)
    cache = pathlib.Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    work = pathlib.Path(tempfile.mkdtemp(prefix="lancer-radiosity-run-"))
    t0 = time.monotonic()
    print(f"radiosity: {SCENE.relative_to(REPO)} at {args.size}x{args.size}, {args.spp} spp, 2 threads, "
          f"{os.cpu_count()} cores; lancer {build_dir() / 'bin' / 'lancer'}; load {os.getloadavg()}", flush=True)
    ref, var, ref_meta = reference(args, cache, work)
    bench = Bench(args, ref, var, work)
    keep = bench.keep
    ref_mean = ref[keep].mean(0)
    print(f"masked (the light and its edges): {int((~keep).sum())} of {keep.size} pixels; reference noise "
          f"(RMSE of its mean, unmasked pixels) {np.sqrt(np.mean(var[keep])):.5f}", flush=True)
    parts = args.parts.split(",")
    if "sizes" in parts:
        bench.sizes([43, 22] if args.quick else [43, 22, 11],
                    [m for m in METHODS if not (args.quick and m == "progressive rays")])
    if "ff" in parts:
        bench.ff(args.quick)
    if "hier" in parts:
        bench.hier(args.quick)
    if "prog" in parts:
        bench.prog(args.quick)
    if "checks" in parts:
        bench.checks()
    if not args.no_retry:
        bench.retry_busy()
    tables(bench, ref_mean)
    targets(bench)
    plot(bench, args)
    shutil.rmtree(work, ignore_errors=True)
    print(f"total {time.monotonic() - t0:.0f} s; load {os.getloadavg()}")
    slim = [{k: v for k, v in r.items() if k != "result"} for r in bench.rows]
    print(json.dumps({"size": args.size, "spp": args.spp, "reference": {"spp": args.ref_spp, "chunks": args.ref_chunks,
                      **ref_meta, "mean": ref_mean.tolist()}, "rows": slim, "skipped": bench.skipped}))


if __name__ == "__main__":
    main()
