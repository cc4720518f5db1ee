"""L-system plants: the forest's render time, instanced plants against flat ones, and the cost
of the derivation by its number of steps (benchmarks/lsystem/README.md).

    .venv/bin/python benchmarks/lsystem/bench.py [--repeat 3] [--parts forest,forest_flat,instancing,scaling]
        [--forest-spp 16] [--spp 16] [--size 320] [--iterations 5,6,7,8,9] [--threads 2]
        [--busy 0.3] [--retries 2] [--wait 10] [--retry-seconds 240]

Every run is the CLI (build/bin/lancer, or $LANCER_BUILD_DIR/bin/lancer) in its own process,
--threads 2 (this machine has 2 cores); each figure is the median of --repeat runs (default
3); runs that are compared are interleaved (A, B, A, B, ...) so that a change in the
machine's load hits both. The plants' figures come from the note each plant writes to the
report ("... N branches, M leaf triangles (stored once: ...); generated in G ms, Embree X
MiB built in B ms"); times from the report's phases_seconds, memory from
peak_memory_bytes (the process's peak resident set), wall time around the process. The
machine is shared: each run also gives the CPU the other processes took meanwhile (from
/proc/stat, in cores), and a run during which they took more than --busy cores is measured
again after --wait seconds (at most --retries times, --retry-seconds in all); the quietest
measurement is kept.

  forest       scenes/forest.json (1,000 instances of three plant prototypes: two stochastic
               L-systems and a fractal tree) at 640x360, --forest-spp 16: render time
               (phases_seconds.render) and the CLI's wall time, against the issue's target
               of 30 s (printed, not asserted);
  forest_flat  the same with every repeated branch of every prototype placed as a part
               (prototypes.NAME[0].instance_min_primitives=1, the plugin's first rule; as
               shipped, no branch of these plants is large enough), the 1,000 scene
               instances kept; interleaved with `forest`;
  instancing   every repeat placed (instance_min_primitives=1) against flat
               (objects[1].instancing=false) for scenes/tree.json (the
               ABOP bush, Figure 1.25) at iterations 7 and 8, and for the fractal tree
               prototype of forest.json alone (a scene written to a temporary file: that
               tree on a ground quad, forest.json's lights, materials and integrator, a
               camera framing it) at its depth 6 and at depth 8; at --size^2 (320), --spp
               (16): stored and flattened branches and leaves, Embree MiB, Embree build ms,
               generation ms, render s, peak memory, and the ratios instanced / flat;
  scaling      scenes/tree.json at iterations 5..9 (--iterations), instanced and flat,
               with `lancer info` (the scene is built, not rendered: the peak memory is
               the build's, no film): modules, generation ms, Embree build ms and MiB, peak
               memory, and that peak over the same scene without the plant.

Prints tables and ratios and, last, one JSON line with every run. Benchmarks print figures;
nothing here asserts a time.
"""
import argparse
import json
import os
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from machine_load import children_cpu, proc_busy_seconds  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
TREE = REPO / "scenes" / "tree.json"
FOREST = REPO / "scenes" / "forest.json"
TARGET_SECONDS = 30.0  # the issue's target for the forest (640x360, 16 spp, 2 threads)

NOTE = re.compile(
    r"^(?P<where>[^:]+): (?P<what>.*?): (?P<branches>\d+) branches, (?P<leaves>\d+) leaf triangles"
    r"(?: \(stored once: (?P<stored_branches>\d+) branches, (?P<stored_leaves>\d+) leaf triangles, "
    r"in (?P<pieces>\d+) pieces placed by (?P<parts>\d+) parts\))?"
    r"; generated in (?P<generate_ms>[\d.]+) ms, Embree (?P<embree_mib>[\d.]+) MiB built in (?P<build_ms>[\d.]+) ms$")
MODULES = re.compile(r"L-system of \d+ steps?, (?P<modules>[\d,]+) modules?")


def build_dir():
    return pathlib.Path(os.environ.get("LANCER_BUILD_DIR", REPO / "build")).resolve()


def lancer():
    return str(build_dir() / "bin" / "lancer")


def binaries():
    """The modification times of the CLI and of the plugin (a rebuild during a run shows here)."""
    out = {}
    for p in (build_dir() / "bin" / "lancer", build_dir() / "lib" / "lancer" / "plugins" / "lsystem.so"):
        out[p.name] = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(p.stat().st_mtime)) if p.exists() else "?"
    return out


def parse_notes(report):
    """The plants' notes of a report: {where: figures}."""
    plants = {}
    for line in report.get("notes", []):
        m = NOTE.match(line)
        if not m:
            continue
        d = m.groupdict()
        p = {"what": d["what"]}
        for k in ("branches", "leaves", "stored_branches", "stored_leaves", "pieces", "parts"):
            p[k] = int(d[k]) if d[k] is not None else None
        if p["stored_branches"] is None:  # one piece: stored as drawn
            p["stored_branches"], p["stored_leaves"], p["pieces"], p["parts"] = p["branches"], p["leaves"], 1, 1
        for k in ("generate_ms", "embree_mib", "build_ms"):
            p[k] = float(d[k])
        mm = MODULES.search(d["what"])
        p["modules"] = int(mm["modules"].replace(",", "")) if mm else None
        plants[d["where"]] = p
    return plants


class Runner:
    def __init__(self, args, work):
        self.args, self.work = args, work
        self.runs = []
        self.count = 0
        self.retried = 0
        self.retry_spent = 0.0

    def run(self, tag, scene, sets=(), render=True, width=None, height=None, spp=None):
        """One configuration; measured again (after --wait seconds, at most --retries times, within
        --retry-seconds in all) while other processes took more than --busy cores during it; the
        quietest measurement is kept."""
        row = self._run(tag, scene, sets, render, width, height, spp)
        tries = 0
        while (row["others"] > self.args.busy and tries < self.args.retries
               and self.retry_spent < self.args.retry_seconds):
            tries += 1
            t0 = time.monotonic()
            print(f"    ({tag}: others took {row['others']:.2f} cores; measured again in {self.args.wait:.0f} s)",
                  flush=True)
            time.sleep(self.args.wait)
            again = self._run(tag, scene, sets, render, width, height, spp)
            self.retry_spent += time.monotonic() - t0
            self.retried += 1
            if again["others"] < row["others"]:
                row = again
        row["retries"] = tries
        self.runs.append(row)
        return row

    def _run(self, tag, scene, sets, render, width, height, spp):
        """One CLI process; returns a row: the report's figures, the plants' notes, the meter."""
        self.count += 1
        rep = self.work / f"run{self.count}.report.json"
        if render:
            exr = self.work / f"run{self.count}.exr"
            cmd = [lancer(), "render", str(scene), "-o", str(exr), "--report", str(rep),
                   "--spp", str(spp), "--threads", str(self.args.threads)]
            if width:
                cmd += ["--set", f"film.width={width}", "--set", f"film.height={height}"]
        else:
            cmd = [lancer(), "info", str(scene)]
        for s in sets:
            cmd += ["--set", s]
        load, busy0, cpu0, t0 = os.getloadavg()[0], proc_busy_seconds(), children_cpu(), time.monotonic()
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=self.args.timeout)
        wall = time.monotonic() - t0
        cpu = children_cpu() - cpu0
        others = max(0.0, (proc_busy_seconds() - busy0 - cpu) / wall)
        if r.returncode != 0:
            raise RuntimeError(f"{tag}: {' '.join(cmd)} failed: {r.stderr.strip()[-2000:]}")
        report = json.loads(rep.read_text() if render else r.stdout)
        if render:
            exr.unlink(missing_ok=True)
        row = {"tag": tag, "sets": list(sets), "render": render, "wall": wall, "cores": cpu / wall,
               "others": others, "load": load, "phases": report["phases_seconds"],
               "peak_memory_bytes": report["peak_memory_bytes"], "plants": parse_notes(report)}
        if render:
            row["rays"] = report["rays"]["total"]
            row["render_seconds"] = report["phases_seconds"]["render"]
        return row


def med(rows, f):
    return statistics.median(f(r) for r in rows)


def meter(rows):
    return (f"[cores {med(rows, lambda r: r['cores']):.2f}, others {max(r['others'] for r in rows):.2f}, "
            f"load {max(r['load'] for r in rows):.2f}]")


def mb(b):
    return b / 1e6


def ratio(a, b):
    return a / b if b else float("nan")


# --- the forest ------------------------------------------------------------------------
def forest(runner, args, flat):
    print(f"\n== forest: {FOREST.relative_to(REPO)}, 640x360, {args.forest_spp} spp, {args.threads} threads, "
          f"median of {args.repeat} ==", flush=True)
    names = list(json.loads(FOREST.read_text())["prototypes"])
    # As shipped, repeated branches become parts only when they draw 1,024 primitives or
    # more (none of the forest's plants has such a branch); "all placed" makes every
    # repeat a part (instance_min_primitives=1), as the plugin first did.
    flat_sets = [f"prototypes.{n}[0].instance_min_primitives=1" for n in names]
    modes = [("as shipped", [])] + ([("all placed", flat_sets)] if flat else [])
    rows = {m: [] for m, _ in modes}
    for k in range(args.repeat):
        for m, sets in modes:
            r = runner.run(f"forest {m}", FOREST, sets, width=640, height=360, spp=args.forest_spp)
            rows[m].append(r)
            print(f"  run {k + 1} {m:12s} render {r['render_seconds']:6.2f} s  wall {r['wall']:6.2f} s  "
                  f"peak {mb(r['peak_memory_bytes']):6.1f} MB  [cores {r['cores']:.2f}, others {r['others']:.2f}, "
                  f"load {r['load']:.2f}]", flush=True)
    out = {}
    print(f"\n  {'forest':12s} {'render s':>9s} {'wall s':>8s} {'build s':>8s} {'peak MB':>8s} {'Mrays/s':>8s} "
          f"{'Embree MiB (plants)':>20s}")
    for m, _ in modes:
        rs = rows[m]
        render = med(rs, lambda r: r["render_seconds"])
        wall = med(rs, lambda r: r["wall"])
        build = med(rs, lambda r: r["phases"]["build"])
        peak = med(rs, lambda r: r["peak_memory_bytes"])
        mib = sum(p["embree_mib"] for p in rs[0]["plants"].values())
        out[m] = {"render_seconds": render, "wall_seconds": wall, "build_seconds": build, "peak_memory_bytes": peak,
                  "rays": rs[0]["rays"], "plants_embree_mib": mib,
                  "render_runs": [r["render_seconds"] for r in rs], "wall_runs": [r["wall"] for r in rs],
                  "plants": rs[0]["plants"]}
        print(f"  {m:12s} {render:9.2f} {wall:8.2f} {build:8.3f} {mb(peak):8.1f} {rs[0]['rays'] / render / 1e6:8.3f} "
              f"{mib:20.2f}  {meter(rs)}")
    for where, p in rows["as shipped"][0]["plants"].items():
        print(f"  {where}: {p['what']}: {p['branches']} branches, {p['leaves']} leaves "
              f"(stored {p['stored_branches']}, {p['stored_leaves']}; {p['pieces']} pieces, {p['parts']} parts)")
    i = out["as shipped"]
    print(f"  target: under {TARGET_SECONDS:.0f} s: render {i['render_seconds']:.2f} s "
          f"({'under' if i['render_seconds'] < TARGET_SECONDS else 'over'}), wall {i['wall_seconds']:.2f} s "
          f"({'under' if i['wall_seconds'] < TARGET_SECONDS else 'over'}); render / target "
          f"{i['render_seconds'] / TARGET_SECONDS:.2f}")
    if flat:
        f = out["all placed"]
        print(f"  as shipped / all placed: render {ratio(i['render_seconds'], f['render_seconds']):.3f}, "
              f"plants' Embree MiB {ratio(i['plants_embree_mib'], f['plants_embree_mib']):.3f}, "
              f"peak memory {ratio(i['peak_memory_bytes'], f['peak_memory_bytes']):.3f}; rays "
              f"{i['rays']} and {f['rays']}")
    return out


# --- instancing on and off -------------------------------------------------------------------
def fractal_scene(work):
    """forest.json's fractal prototype alone on a ground quad, with forest.json's lights."""
    f = json.loads(FOREST.read_text())
    scene = {k: f[k] for k in ("lancer", "film", "integrator", "textures", "lights", "materials")}
    scene["camera"] = {"type": "perspective", "position": [0, 0.85, 2.3], "look_at": [0, 0.8, 0], "up": [0, 1, 0],
                       "fov": 40}
    scene["objects"] = [{"type": "quad", "name": "ground", "material": "ground", "corner": [-4, 0, -4],
                         "edge_u": [0, 0, 8], "edge_v": [8, 0, 0]},
                        dict(f["prototypes"]["fractal"][0], name="fractal")]
    path = work / "fractal_alone.json"
    path.write_text(json.dumps(scene, indent=1))
    return path


def instancing(runner, args, work):
    print(f"\n== instancing on and off: {args.size}x{args.size}, {args.spp} spp, {args.threads} threads, "
          f"median of {args.repeat} ==", flush=True)
    fractal = fractal_scene(work)
    cases = [("bush, 7 steps", TREE, ["objects[1].iterations=7"]),
             ("bush, 8 steps", TREE, ["objects[1].iterations=8"]),
             ("fractal, depth 6", fractal, []),
             ("fractal, depth 8", fractal, ["objects[1].depth=8"])]
    out = []
    for label, scene, sets in cases:
        rows = {"instanced": [], "flat": []}
        for _ in range(args.repeat):
            for m, extra in (("instanced", ["objects[1].instance_min_primitives=1"]), ("flat", ["objects[1].instancing=false"])):
                rows[m].append(runner.run(f"{label} {m}", scene, sets + extra, width=args.size, height=args.size,
                                          spp=args.spp))
        case = {"case": label, "scene": str(scene.relative_to(REPO)) if scene.is_relative_to(REPO) else "fractal_alone",
                "sets": sets}
        for m, rs in rows.items():
            p = rs[0]["plants"]["objects[1]"]
            case[m] = {"branches": p["branches"], "leaves": p["leaves"], "stored_branches": p["stored_branches"],
                       "stored_leaves": p["stored_leaves"], "pieces": p["pieces"], "parts": p["parts"],
                       "modules": p["modules"], "embree_mib": p["embree_mib"],
                       "build_ms": med(rs, lambda r: r["plants"]["objects[1]"]["build_ms"]),
                       "generate_ms": med(rs, lambda r: r["plants"]["objects[1]"]["generate_ms"]),
                       "render_seconds": med(rs, lambda r: r["render_seconds"]),
                       "peak_memory_bytes": med(rs, lambda r: r["peak_memory_bytes"]),
                       "rays": rs[0]["rays"], "render_runs": [r["render_seconds"] for r in rs],
                       "meter": meter(rs)}
        out.append(case)
        i, f = case["instanced"], case["flat"]
        print(f"  {label}: {i['branches']} branches, {i['leaves']} leaf triangles"
              + (f", {i['modules']:,} modules" if i["modules"] else "")
              + f"; instanced: stored {i['stored_branches']} branches, {i['stored_leaves']} leaves in "
              f"{i['pieces']} pieces placed by {i['parts']} parts", flush=True)
        for m in ("instanced", "flat"):
            c = case[m]
            print(f"    {m:9s} Embree {c['embree_mib']:6.2f} MiB, built {c['build_ms']:6.1f} ms, generated "
                  f"{c['generate_ms']:6.1f} ms, render {c['render_seconds']:6.3f} s "
                  f"({', '.join(f'{x:.3f}' for x in c['render_runs'])}), peak {mb(c['peak_memory_bytes']):6.1f} MB, "
                  f"{c['rays']} rays {c['meter']}", flush=True)
    print(f"\n  {'case':18s} {'branches st/flat':>17s} {'leaves st/flat':>16s} {'MiB inst':>8s} {'MiB flat':>8s} "
          f"{'build ms i/f':>13s} {'gen ms i/f':>12s} {'render s i/f':>14s} {'peak MB i/f':>13s}")
    for c in out:
        i, f = c["instanced"], c["flat"]
        print(f"  {c['case']:18s} {i['stored_branches']:>7d}/{f['branches']:<9d} {i['stored_leaves']:>6d}/{f['leaves']:<9d} "
              f"{i['embree_mib']:8.2f} {f['embree_mib']:8.2f} {i['build_ms']:6.1f}/{f['build_ms']:<6.1f} "
              f"{i['generate_ms']:5.1f}/{f['generate_ms']:<6.1f} {i['render_seconds']:6.3f}/{f['render_seconds']:<7.3f} "
              f"{mb(i['peak_memory_bytes']):6.1f}/{mb(f['peak_memory_bytes']):<6.1f}")
    print("\n  ratios instanced / flat (Embree MiB from the note's two decimals; rays: the counts of the two renders, "
          "whose paths differ only by rounding):")
    print(f"  {'case':18s} {'stored prims':>12s} {'Embree MiB':>10s} {'build':>7s} {'generate':>8s} {'render':>7s} "
          f"{'peak mem':>8s} {'rays':>7s}")
    for c in out:
        i, f = c["instanced"], c["flat"]
        prims = ratio(i["stored_branches"] + i["stored_leaves"], f["branches"] + f["leaves"])
        c["ratios"] = {"stored_primitives": prims, "embree_mib": ratio(i["embree_mib"], f["embree_mib"]),
                       "build_ms": ratio(i["build_ms"], f["build_ms"]),
                       "generate_ms": ratio(i["generate_ms"], f["generate_ms"]),
                       "render_seconds": ratio(i["render_seconds"], f["render_seconds"]),
                       "peak_memory": ratio(i["peak_memory_bytes"], f["peak_memory_bytes"])}
        r = c["ratios"]
        print(f"  {c['case']:18s} {prims:12.3f} {r['embree_mib']:10.3f} {r['build_ms']:7.3f} {r['generate_ms']:8.3f} "
              f"{r['render_seconds']:7.3f} {r['peak_memory']:8.3f} {ratio(i['rays'], f['rays']):7.4f}")
    return out


# --- derivation scaling ----------------------------------------------------------------------------
def scaling(runner, args, work):
    its = [int(x) for x in args.iterations.split(",")]
    print(f"\n== derivation scaling: {TREE.relative_to(REPO)} at iterations {its[0]}..{its[-1]}, built by "
          f"`lancer info` (no render), median of {args.repeat} ==", flush=True)
    base = json.loads(TREE.read_text())
    base["objects"] = base["objects"][:1]
    ground = work / "tree_ground_only.json"
    ground.write_text(json.dumps(base))
    baseline = med([runner.run("ground only", ground, render=False) for _ in range(args.repeat)],
                   lambda r: r["peak_memory_bytes"])
    print(f"  the same scene without the plant: peak {mb(baseline):.1f} MB", flush=True)
    out = []
    for n in its:
        rows = {"instanced": [], "flat": []}
        for _ in range(args.repeat):
            for m, extra in (("instanced", ["objects[1].instance_min_primitives=1"]), ("flat", ["objects[1].instancing=false"])):
                rows[m].append(runner.run(f"tree {n} {m}", TREE, [f"objects[1].iterations={n}"] + extra,
                                          render=False))
        row = {"iterations": n}
        for m, rs in rows.items():
            p = rs[0]["plants"]["objects[1]"]
            row[m] = {"modules": p["modules"], "branches": p["branches"], "leaves": p["leaves"],
                      "stored_branches": p["stored_branches"], "stored_leaves": p["stored_leaves"],
                      "embree_mib": p["embree_mib"],
                      "generate_ms": med(rs, lambda r: r["plants"]["objects[1]"]["generate_ms"]),
                      "build_ms": med(rs, lambda r: r["plants"]["objects[1]"]["build_ms"]),
                      "peak_memory_bytes": med(rs, lambda r: r["peak_memory_bytes"]),
                      "scene_build_seconds": med(rs, lambda r: r["phases"]["build"])}
        out.append(row)
        print(f"  iterations {n}: {row['instanced']['modules']:,} modules {meter(rows['instanced'] + rows['flat'])}",
              flush=True)
    print(f"\n  {'it':>2s} {'modules':>9s} {'branches':>8s} {'leaves':>7s} {'stored':>13s} {'gen ms i/f':>13s} "
          f"{'build ms i/f':>13s} {'MiB i/f':>11s} {'peak MB i/f':>13s} {'over base MB i/f':>17s} {'ns/module flat':>14s}")
    for r in out:
        i, f = r["instanced"], r["flat"]
        print(f"  {r['iterations']:2d} {i['modules']:9,d} {i['branches']:8d} {i['leaves']:7d} "
              f"{i['stored_branches']:>6d}/{i['stored_leaves']:<6d} {i['generate_ms']:6.1f}/{f['generate_ms']:<6.1f} "
              f"{i['build_ms']:6.1f}/{f['build_ms']:<6.1f} {i['embree_mib']:5.2f}/{f['embree_mib']:<5.2f} "
              f"{mb(i['peak_memory_bytes']):6.1f}/{mb(f['peak_memory_bytes']):<6.1f} "
              f"{mb(i['peak_memory_bytes'] - baseline):8.1f}/{mb(f['peak_memory_bytes'] - baseline):<8.1f} "
              f"{f['generate_ms'] * 1e6 / f['modules']:14.0f}")
    for a, b in zip(out, out[1:]):
        ia, ib = a["instanced"], b["instanced"]
        print(f"  {a['iterations']} -> {b['iterations']}: modules x{ratio(ib['modules'], ia['modules']):.2f}, "
              f"generation x{ratio(ib['generate_ms'], ia['generate_ms']):.2f}, "
              f"build x{ratio(ib['build_ms'], ia['build_ms']):.2f} (flat x"
              f"{ratio(b['flat']['build_ms'], a['flat']['build_ms']):.2f}), peak over base x"
              f"{ratio(ib['peak_memory_bytes'] - baseline, ia['peak_memory_bytes'] - baseline):.2f}")
    return {"baseline_peak_memory_bytes": baseline, "rows": out}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each configuration; the median is printed")
    ap.add_argument("--parts", default="forest,forest_flat,instancing,scaling")
    ap.add_argument("--forest-spp", type=int, default=16)
    ap.add_argument("--spp", type=int, default=16, help="spp of the instancing renders")
    ap.add_argument("--size", type=int, default=320, help="square film of the instancing renders")
    ap.add_argument("--iterations", default="5,6,7,8,9", help="derivation steps of the scaling part")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=600, help="a run is stopped after this many seconds")
    ap.add_argument("--busy", type=float, default=0.3,
                    help="cores other processes may take during a run before it is measured again")
    ap.add_argument("--retries", type=int, default=2, help="measurements again of a busy run, at most")
    ap.add_argument("--wait", type=float, default=10, help="seconds to wait before measuring a busy run again")
    ap.add_argument("--retry-seconds", type=float, default=240, help="time all measurements again may take")
    args = ap.parse_args()
    parts = args.parts.split(",")
    work = pathlib.Path(tempfile.mkdtemp(prefix="lancer-lsystem-bench-"))
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True).stdout.strip()
    except OSError:
        commit = "?"
    t0 = time.monotonic()
    built = binaries()
    print(f"lsystem: {os.cpu_count()} cores, {args.threads} threads; lancer {lancer()} (HEAD {commit}; built "
          + ", ".join(f"{k} {v}" for k, v in built.items()) + f"); load {os.getloadavg()}", flush=True)
    runner = Runner(args, work)
    result = {"repeat": args.repeat, "threads": args.threads, "commit": commit}
    try:
        if "forest" in parts:
            result["forest"] = forest(runner, args, "forest_flat" in parts)
        if "instancing" in parts:
            result["instancing"] = instancing(runner, args, work)
        if "scaling" in parts:
            result["scaling"] = scaling(runner, args, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if binaries() != built:
        print(f"\nWARNING: the build changed during the run ({binaries()}): the figures mix two builds")
    result["built"] = built
    busy = [r for r in runner.runs if r["others"] > args.busy]
    print(f"\ntotal {time.monotonic() - t0:.0f} s, {runner.count} runs ({runner.retried} of them measurements again, "
          f"{runner.retry_spent:.0f} s); kept runs with others above {args.busy} cores: {len(busy)}"
          + (f" ({', '.join(sorted(set(r['tag'] for r in busy)))})" if busy else "") + f"; load {os.getloadavg()}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
