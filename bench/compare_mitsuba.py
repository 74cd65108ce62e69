#!/usr/bin/env python3
"""Side-by-side benchmark: mcrender against Mitsuba 3 on the Cornell box.

    python3 bench/compare_mitsuba.py            # full run (about 5 minutes on 2 cores)
    python3 bench/compare_mitsuba.py --quick    # a quarter of the samples, 2 timing runs
    python3 bench/compare_mitsuba.py --sampler sobol   # mcrender with another sampler
    python3 bench/compare_mitsuba.py --backends bvh8 embree   # each mcrender row per backend
    python3 bench/compare_mitsuba.py --binary target/release/mcrender target/pgo/mcrender
                                        # each mcrender row per binary, runs interleaved

The first run creates bench/.venv (mitsuba 3.9.1, drjit 1.5.0, numpy from
bench/requirements.txt) and re-runs itself in it. Mitsuba's fast variant
llvm_ad_rgb needs Debian's libllvm19 (see bench/README.md); without it the
script falls back to scalar_rgb and says so.

Both renderers render crates/render/tests/data/cornell-box/scene.xml (Mitsuba's
mi.cornell_box(), 256x256, box filter) and are compared with Mitsuba's own
references in crates/render/tests/data/ (cornell_gi_box.exr, 32768 spp, for
max_depth -1; cornell_direct_box.exr, 131072 spp, for max_depth 2 and direct).

For every case: Mitsuba renders S spp (several warm runs, scene load and the
first, JIT-compiling render excluded); mcrender renders S/4, S/2 and S spp,
a fit relMSE = c/spp + r0 (r0: the reference's own relMSE) gives the spp N* at
which mcrender reaches Mitsuba's relMSE, and mcrender renders N* spp several
times. The ratio is min mcrender time at N* / min Mitsuba time at S. Mitsuba and
mcrender runs alternate, and each run records the 1-minute load average.

--backends runs every mcrender configuration once per acceleration backend
(`--accel`); asking for embree builds the binary with `--features embree`
(needs Debian's libembree-dev, see the README), which has both backends.
--binary with several binaries (`[LABEL=]PATH`, the label defaulting to the
binary's folder: `release`, `pgo`, `native`) runs every row once per binary,
interleaved, so that builds are compared in the same minutes.

relMSE = mean over pixels and channels of (x - ref)^2 / (ref^2 + 1e-2).
Progress goes to stderr; the Markdown report goes to stdout and to
bench/results/<date>.md (raw numbers: bench/results/<date>.json).
"""
import argparse
import datetime
import json
import math
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
VENV = os.path.join(HERE, ".venv")
DATA = os.path.join(ROOT, "crates", "render", "tests", "data")
SCENE = os.path.join(DATA, "cornell-box", "scene.xml")
REF_GI = os.path.join(DATA, "cornell_gi_box.exr")
REF_DIRECT = os.path.join(DATA, "cornell_direct_box.exr")
REF_EMITTER = os.path.join(DATA, "cornell_emitter_only_box.exr")
LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"

# The references' own relMSE against the true image, estimated by Mitsuba's
# reference run from its two independent halves (shared/refs/tables.md). It is
# in every measured relMSE, Mitsuba's and mcrender's alike.
R0_GI = 9.65e-6
R0_DIRECT = 2.96e-7

# The cases. "mi" is Mitsuba's configuration, "mc" lists the mcrender
# configurations matched to it (extra command-line arguments).
CASES = [
    dict(key="gi", title="path, max_depth −1 (rr_depth 5)", ref=REF_GI, r0=R0_GI, spp=256,
         fit=(1 / 16, 1 / 8, 1 / 4),
         mi=dict(integrator="path", max_depth=-1),
         mc=[("path, max_depth −1", ["-D", "max_depth=-1"])]),
    dict(key="d2", title="path, max_depth 2", ref=REF_DIRECT, r0=R0_DIRECT, spp=256,
         fit=(1 / 8, 1 / 4, 1 / 2),
         mi=dict(integrator="path", max_depth=2),
         mc=[("path, max_depth 2", ["-D", "max_depth=2"])]),
    dict(key="direct", title="direct, emitter_samples 1, bsdf_samples 0", ref=REF_DIRECT,
         r0=R0_DIRECT, spp=64,
         mi=dict(integrator="direct", emitter_samples=1, bsdf_samples=0),
         mc=[("direct, light-solid-angle", ["--strategy", "light-solid-angle"]),
             ("direct, light-area", ["--strategy", "light-area"]),
             ("direct, mis", ["--strategy", "mis"])]),
    dict(key="direct_mis", title="direct, emitter_samples 1, bsdf_samples 1 (MIS)",
         ref=REF_DIRECT, r0=R0_DIRECT, spp=64,
         mi=dict(integrator="direct", emitter_samples=1, bsdf_samples=1),
         mc=[("direct, mis", ["--strategy", "mis"])]),
]
FIT_FRACTIONS = (1 / 4, 1 / 2, 1)   # mcrender's fit points, x Mitsuba's spp (unless a case says)
NSTAR_CAP = 16          # N* is capped at NSTAR_CAP x Mitsuba's spp


def log(msg):
    print(time.strftime("%H:%M:%S"), msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------
# Bootstrap: run inside bench/.venv
# --------------------------------------------------------------------------

def in_venv():
    return os.path.realpath(sys.prefix) == os.path.realpath(VENV)


def ensure_venv():
    if in_venv():
        return
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        log(f"creating {VENV} (one-time setup)")
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        subprocess.run([py, "-m", "pip", "install", "-q", "-r",
                        os.path.join(HERE, "requirements.txt")], check=True)
    os.execv(py, [py, os.path.abspath(__file__)] + sys.argv[1:])


# --------------------------------------------------------------------------
# Images and metrics
# --------------------------------------------------------------------------

def read_pfm(path):
    """PFM (PF = RGB, Pf = grey): negative scale = little endian, rows bottom to top."""
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    kind, dims, scale, raw = data.split(b"\n", 3)
    w, h = map(int, dims.split())
    ch = 3 if kind.strip() == b"PF" else 1
    dt = "<f4" if float(scale) < 0 else ">f4"
    img = np.frombuffer(raw[:w * h * ch * 4], dtype=dt).reshape(h, w, ch)[::-1]
    return img.astype(np.float64)


def metrics(img, ref, keep):
    import numpy as np
    d2 = (img - ref) ** 2
    rel = d2 / (ref ** 2 + 1e-2)
    return dict(rmse=float(np.sqrt(d2.mean())), relmse=float(rel.mean()),
                relmse_excl_emitter=float(rel[keep].mean()),
                relmse_emitter_px_only=float(rel[~keep].mean()))


# --------------------------------------------------------------------------
# Machine description
# --------------------------------------------------------------------------

def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_state():
    def g(*a):
        try:
            return subprocess.run(["git", "--no-optional-locks", *a], cwd=ROOT,
                                  capture_output=True, text=True).stdout.strip()
        except OSError:
            return ""
    head = g("rev-parse", "--short", "HEAD") or "unknown"
    dirty = g("status", "--porcelain", "--untracked-files=no", "--", "crates", "Cargo.toml", "Cargo.lock")
    return head + (" + uncommitted changes" if dirty else "")


def loadavg():
    return os.getloadavg()[0]


# --------------------------------------------------------------------------
# Runners
# --------------------------------------------------------------------------

class Mitsuba:
    def __init__(self, mi, variant):
        self.mi = mi
        self.variant = variant
        self.src = open(SCENE).read()

    def seed(self, k):
        # scalar variants seed pixel i of block b with seed + b*1024 + i: keep seeds far apart
        return k * (1 << 20) if self.variant.startswith("scalar") else k

    def load(self, cfg, spp):
        mi = self.mi
        if cfg["integrator"] == "direct":
            src = self.src.replace('<integrator type="path">', '<integrator type="direct">').replace(
                '<integer name="max_depth" value="$max_depth"/>',
                f'<integer name="emitter_samples" value="{cfg["emitter_samples"]}"/>'
                f'<integer name="bsdf_samples" value="{cfg["bsdf_samples"]}"/>')
            if src == self.src:
                raise RuntimeError("scene.xml changed: cannot switch Mitsuba to the direct integrator")
            return mi.load_string(src, spp=str(spp), rfilter="box")
        return mi.load_string(self.src, spp=str(spp), max_depth=str(cfg["max_depth"]), rfilter="box")

    def render(self, scene, seed):
        import numpy as np
        load = loadavg()
        t = time.perf_counter()
        c = time.process_time()
        img = np.array(self.mi.render(scene, seed=self.seed(seed)), dtype=np.float64)
        cpu = time.process_time() - c
        wall = time.perf_counter() - t
        return dict(seconds=wall, cpu=cpu, load=load), img[..., :3]


class McRender:
    def __init__(self, binaries, tmp, sampler, backends):
        self.binaries = binaries  # label -> frozen path
        self.tmp = tmp
        self.sampler = sampler
        self.backends = backends
        self.n = 0

    def render(self, binary, extra, spp, seed):
        self.n += 1
        out = os.path.join(self.tmp, f"mc{self.n}.pfm")
        st = os.path.join(self.tmp, f"mc{self.n}.json")
        cmd = [self.binaries[binary], "render", SCENE, *extra, "--spp", str(spp), "--seed", str(seed),
               "--sampler", self.sampler, "-o", out, "--stats", st]
        load = loadavg()
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            raise RuntimeError(f"mcrender failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
        stats = json.load(open(st))
        img = read_pfm(out)
        os.remove(out)
        os.remove(st)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        return dict(seconds=stats["seconds"]["render"], cpu=cpu, process_wall=wall, load=load,
                    threads=stats.get("threads"), integrator=stats.get("integrator"),
                    spp_done=stats.get("spp")), img


# --------------------------------------------------------------------------
# The benchmark
# --------------------------------------------------------------------------

def fit_inverse_spp(points, r0):
    """points: [(spp, relmse)]. relMSE = c/spp + r0: c (mean of (relMSE - r0) spp,
    unbiased since E[relMSE - r0] = c/spp), the spread of those products, and
    the free log-log slope."""
    import numpy as np
    xs = np.array([p[0] for p in points], dtype=float)
    ys = np.array([p[1] for p in points], dtype=float) - r0
    if np.any(ys <= 0):
        return dict(c=float("nan"), spread=float("nan"), slope=float("nan"))
    prods = xs * ys
    slope = float(np.polyfit(np.log(xs), np.log(ys), 1)[0]) if len(xs) > 1 else float("nan")
    return dict(c=float(np.mean(prods)), spread=float(prods.max() / prods.min()),
                slope=slope)


def run_case(case, mits, mc, refs, keep, spp_scale, reps):
    import numpy as np
    S = max(1, int(round(case["spp"] * spp_scale)))
    ref = refs[case["ref"]]
    r0 = case["r0"]
    px = ref.shape[0] * ref.shape[1]
    seed = 1000 * (CASES.index(case) + 1)

    t = time.perf_counter()
    scene = mits.load(case["mi"], S)
    load_s = time.perf_counter() - t
    first, _ = mits.render(scene, seed)
    log(f"[{case['key']}] Mitsuba: scene load {load_s:.3f} s, first render (JIT) {first['seconds']:.3f} s")

    mi_runs = []

    def mi_run():
        m, img = mits.render(scene, seed + 1 + len(mi_runs))
        m.update(metrics(img, ref, keep))
        mi_runs.append(m)
        log(f"[{case['key']}] Mitsuba {S} spp: {m['seconds']:.3f} s (cpu {m['cpu']:.2f}) "
            f"relMSE {m['relmse']:.3e}  load {m['load']:.2f}")

    fit_spp = sorted({max(1, int(round(S * f))) for f in case.get("fit", FIT_FRACTIONS)})
    several = len(mc.binaries) > 1
    mcs = [dict(label=f"{lab} [{backend}{', ' + binary if several else ''}]", binary=binary,
                args=[*args, "--accel", backend], fit=[], nstar_runs=[])
           for lab, args in case["mc"] for backend in mc.backends for binary in mc.binaries]

    # phase 1: mcrender at the fit points (one run each), after one Mitsuba run
    mi_run()
    for i, n in enumerate(fit_spp):
        for m in mcs:
            r, img = mc.render(m["binary"], m["args"], n, seed + 100 + i)
            r.update(metrics(img, ref, keep))
            r["spp"] = n
            m["fit"].append(r)
            log(f"[{case['key']}] mcrender {m['label']} {n} spp: {r['seconds']:.3f} s "
                f"(cpu {r['cpu']:.2f}) relMSE {r['relmse']:.3e}  load {r['load']:.2f}")

    target = float(np.mean([r["relmse"] for r in mi_runs]))
    for m in mcs:
        f = fit_inverse_spp([(r["spp"], r["relmse"]) for r in m["fit"]], r0)
        m.update(f)
        if math.isfinite(f["c"]) and target > r0:
            nstar = int(math.ceil(f["c"] / (target - r0)))
        else:
            nstar = NSTAR_CAP * S
        m["nstar_uncapped"] = nstar
        m["nstar"] = max(1, min(nstar, NSTAR_CAP * S))
        log(f"[{case['key']}] fit {m['label']}: c = {f['c']:.4g}, spread {f['spread']:.3f}, "
            f"slope {f['slope']:.3f} -> N* = {m['nstar']} spp for relMSE {target:.3e}")

    # phase 2: mcrender at N*, alternating with Mitsuba
    for k in range(reps):
        mi_run()
        for m in mcs:
            r, img = mc.render(m["binary"], m["args"], m["nstar"], seed + 200 + k)
            r.update(metrics(img, ref, keep))
            r["spp"] = m["nstar"]
            m["nstar_runs"].append(r)
            log(f"[{case['key']}] mcrender {m['label']} N*={m['nstar']} spp: {r['seconds']:.3f} s "
                f"(cpu {r['cpu']:.2f}) relMSE {r['relmse']:.3e}  load {r['load']:.2f}")

    def summary(runs, spp):
        best = min(runs, key=lambda r: r["seconds"])
        return dict(spp=spp, runs=len(runs),
                    seconds=best["seconds"], seconds_median=float(np.median([r["seconds"] for r in runs])),
                    cpu=min(r["cpu"] for r in runs),
                    cores=best["cpu"] / best["seconds"],
                    msamples_per_s=px * spp / best["seconds"] / 1e6,
                    rmse=float(np.mean([r["rmse"] for r in runs])),
                    relmse=float(np.mean([r["relmse"] for r in runs])),
                    relmse_excl_emitter=float(np.mean([r["relmse_excl_emitter"] for r in runs])),
                    load_min=min(r["load"] for r in runs), load_max=max(r["load"] for r in runs))

    mi_sum = summary(mi_runs, S)
    mi_sum.update(first_render_seconds=first["seconds"], load_seconds=load_s)
    for m in mcs:
        m["nstar_summary"] = summary(m["nstar_runs"], m["nstar"])
        at_s = [r for r in m["fit"] if r["spp"] == S]
        m["equal_spp_summary"] = summary(at_s, S) if at_s else None
        m["ratio_wall"] = m["nstar_summary"]["seconds"] / mi_sum["seconds"]
        m["ratio_cpu"] = m["nstar_summary"]["cpu"] / mi_sum["cpu"]
        # independent estimate from the largest fit point alone: time x error product
        e = max(m["fit"], key=lambda r: r["spp"])
        m["efficiency_ratio_fit"] = ((e["seconds"] * (e["relmse"] - r0)) /
                                     (mi_sum["seconds"] * (target - r0)))
        # pooled: every mcrender run of this configuration (fit points and N* runs)
        # estimates c; the spp needed for the target follows, at N*'s time per spp
        prods = np.array([(r["relmse"] - r0) * r["spp"] for r in m["fit"] + m["nstar_runs"]])
        mi_rel = np.array([r["relmse"] - r0 for r in mi_runs])
        m["c_pooled"] = float(prods.mean())
        m["nstar_pooled"] = m["c_pooled"] / (target - r0)
        m["ratio_pooled"] = (m["nstar_pooled"] * m["nstar_summary"]["seconds"] / m["nstar"]
                             / mi_sum["seconds"])
        # relative standard error of the pooled ratio (from the spread of relMSE across runs)
        m["ratio_pooled_rel_se"] = float(math.sqrt(
            (prods.std(ddof=1) / prods.mean()) ** 2 / len(prods)
            + (mi_rel.std(ddof=1) / mi_rel.mean()) ** 2 / len(mi_rel)))
        # the same on the pixels that do not see the light (no r0 known for them: r0 above, tiny)
        prods_x = np.array([(r["relmse_excl_emitter"] - r0) * r["spp"] for r in m["fit"] + m["nstar_runs"]])
        tgt_x = float(np.mean([r["relmse_excl_emitter"] for r in mi_runs]))
        m["ratio_pooled_excl_emitter"] = (float(prods_x.mean()) / (tgt_x - r0) * m["nstar_summary"]["seconds"]
                                          / m["nstar"] / mi_sum["seconds"])
        m["integrator_stats"] = m["fit"][0].get("integrator")
        m["threads"] = m["fit"][0].get("threads")
    return dict(key=case["key"], title=case["title"], spp=S, r0=r0,
                reference=os.path.relpath(case["ref"], ROOT), mitsuba_target_relmse=target,
                mitsuba=mi_sum, mitsuba_runs=mi_runs, mcrender=mcs)


# --------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------

def fmt_load(s):
    return f"{s['load_min']:.1f}–{s['load_max']:.1f}" if s["runs"] > 1 else f"{s['load_min']:.1f}"


def backfill(results):
    """Fields that older result files lack."""
    def cores(runs):
        best = min(runs, key=lambda r: r["seconds"])
        return best["cpu"] / best["seconds"]
    for r in results:
        r["mitsuba"].setdefault("cores", cores(r["mitsuba_runs"]))
        for m in r["mcrender"]:
            m["nstar_summary"].setdefault("cores", cores(m["nstar_runs"]))
            if m["equal_spp_summary"]:
                m["equal_spp_summary"].setdefault("cores", cores([x for x in m["fit"] if x["spp"] == r["spp"]]))


def report(results, info):
    backfill(results)
    L = [f"# mcrender vs Mitsuba 3 — Cornell box 256², box filter ({info['date']})", ""]
    L += [f"- Machine: {info['nproc']} CPUs (nproc), {info['cpu']}; {info['mem']}; {info['os']}",
          f"- Load average (1/5/15 min) at start: {info['load_start']}; at end: {info['load_end']}",
          f"- Mitsuba {info['mitsuba']} (drjit {info['drjit']}), variant `{info['variant']}`"
          + (f" — {info['variant_note']}" if info.get("variant_note") else ""),
          f"- {info['mcrender_version']} (git {info['git']}), binaries `{info['binary_profile']}`, "
          f"{info['mc_threads']} threads, sampler `{info.get('sampler', 'independent')}`",
          f"- Mode: {'quick' if info['quick'] else 'full'}; timings: Mitsuba min of {info['mi_reps']} warm "
          f"runs (scene load and first JIT render excluded), mcrender min of {info['reps']} runs at N* "
          f"(`seconds.render` from `--stats`, scene load excluded); runs alternate; whole script "
          f"{info['total_seconds']:.0f} s",
          "- relMSE = mean over pixels and channels of (x − ref)² / (ref² + 1e-2) against Mitsuba's "
          "references (`cornell_gi_box.exr` 32768 spp for max_depth −1, `cornell_direct_box.exr` "
          "131072 spp otherwise); RMSE and relMSE are means over the runs of a row. "
          "\"excl. emitter px\" leaves out the "
          f"{info['emitter_px']} pixels that see the light (its edge carries most of the direct-lighting error).",
          "- seconds: the fastest run; CPU s: the least CPU time of the runs (all threads); cores = CPU "
          "time / wall time of the fastest run, i.e. how much of the 2 cores it got. Ratio = mcrender seconds at N* / Mitsuba seconds at the same relMSE "
          "(> 1: mcrender is slower); CPU ratio likewise with CPU seconds.",
          ""]
    L += ["| variant | integrator | spp | seconds | CPU s | cores | Msamples/s | RMSE | relMSE | "
          "relMSE excl. emitter px | time to Mitsuba's relMSE (ratio; CPU ratio) | load avg |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        s = r["mitsuba"]
        L.append(f"| Mitsuba `{info['variant']}` | {r['title']} | {s['spp']} | {s['seconds']:.3f} | "
                 f"{s['cpu']:.2f} | {s['cores']:.2f} | {s['msamples_per_s']:.2f} | "
                 f"{s['rmse']:.5f} | {s['relmse']:.3e} | {s['relmse_excl_emitter']:.3e} | 1 (baseline) | "
                 f"{fmt_load(s)} |")
        for m in r["mcrender"]:
            e = m["equal_spp_summary"]
            if e:
                L.append(f"| mcrender | {m['label']} (equal spp, 1 run) | {e['spp']} | {e['seconds']:.3f} | "
                         f"{e['cpu']:.2f} | {e['cores']:.2f} | {e['msamples_per_s']:.2f} | "
                         f"{e['rmse']:.5f} | {e['relmse']:.3e} | {e['relmse_excl_emitter']:.3e} | — | "
                         f"{fmt_load(e)} |")
            n = m["nstar_summary"]
            capped = " (capped)" if m["nstar"] != m["nstar_uncapped"] else ""
            L.append(f"| mcrender | {m['label']} (equal relMSE) | {n['spp']}{capped} | {n['seconds']:.3f} | "
                     f"{n['cpu']:.2f} | {n['cores']:.2f} | {n['msamples_per_s']:.2f} | "
                     f"{n['rmse']:.5f} | {n['relmse']:.3e} | {n['relmse_excl_emitter']:.3e} | "
                     f"**{m['ratio_wall']:.2f}**; {m['ratio_cpu']:.2f} | {fmt_load(n)} |")
    L += ["", "Fit of mcrender's relMSE = c/spp + r0 (r0 = the reference's own relMSE), one render per spp; "
          "spread = max/min of (relMSE − r0)·spp over the fit points (1 = perfect 1/spp); slope = free "
          "log-log slope of relMSE − r0 (−1 expected). The efficiency ratio (t·(relMSE − r0) of mcrender's "
          "largest fit point over Mitsuba's) is an independent estimate of the time ratio. Pooled: c from every "
          "mcrender run of the row (fit points and N* runs), pooled N* = c / (target − r0), pooled ratio = "
          "pooled N* × (seconds per spp at N*) / Mitsuba's seconds; its standard error comes from the "
          "run-to-run spread of relMSE (Mitsuba's and mcrender's). The last column is the pooled ratio for "
          "the relMSE of the pixels that do not see the light (the lighting estimator without the "
          "light's aliased edge, which is the same for every strategy).", "",
          "| Mitsuba case | target relMSE | mcrender | fit spp: relMSE | c | spread | slope | N* | "
          "relMSE at N* | time ratio | efficiency ratio (largest fit point) | pooled N* | pooled ratio ± s.e. | "
          "pooled ratio, excl. emitter px |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        for m in r["mcrender"]:
            pts = ", ".join(f"{p['spp']}: {p['relmse']:.3e}" for p in m["fit"])
            L.append(f"| {r['title']} @ {r['spp']} | {r['mitsuba_target_relmse']:.3e} | {m['label']} | {pts} | "
                     f"{m['c']:.4g} | {m['spread']:.3f} | {m['slope']:.2f} | {m['nstar']} | "
                     f"{m['nstar_summary']['relmse']:.3e} | {m['ratio_wall']:.2f} | "
                     f"{m['efficiency_ratio_fit']:.2f} | {m['nstar_pooled']:.0f} | "
                     f"{m['ratio_pooled']:.2f} ± {m['ratio_pooled'] * m['ratio_pooled_rel_se']:.2f} | "
                     f"{m['ratio_pooled_excl_emitter']:.2f} |")
    gi = next((r for r in results if r["key"] == "gi"), None)
    if gi:
        m = gi["mcrender"][0]
        L += ["", f"**Headline:** to reach the relMSE Mitsuba (`{info['variant']}`) reaches at {gi['spp']} spp of "
              f"path max_depth −1 ({gi['mitsuba_target_relmse']:.3e}, in {gi['mitsuba']['seconds']:.2f} s), "
              f"mcrender needs {m['nstar']} spp and {m['nstar_summary']['seconds']:.2f} s: "
              f"**{m['ratio_wall']:.2f}×** Mitsuba's time ({m['ratio_cpu']:.2f}× its CPU time; "
              f"pooled estimate {m['ratio_pooled']:.2f} ± {m['ratio_pooled'] * m['ratio_pooled_rel_se']:.2f})."]
    L += ["", "mcrender integrators (from `--stats`):", ""]
    seen = set()
    for r in results:
        for m in r["mcrender"]:
            if m["label"] not in seen:
                seen.add(m["label"])
                L.append(f"- {m['label']}: `{m['integrator_stats']}`")
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="a quarter of the samples, 2 timing runs")
    ap.add_argument("--reps", type=int, default=None, help="mcrender runs at N* (default 3, quick 2)")
    ap.add_argument("--variant", default="auto", help="Mitsuba variant: auto (llvm_ad_rgb if libllvm19 "
                    "is there, else scalar_rgb), llvm_ad_rgb or scalar_rgb")
    ap.add_argument("--only", nargs="*", default=None, help="cases to run: " + ", ".join(c["key"] for c in CASES))
    ap.add_argument("--binary", nargs="+", default=None, metavar="[LABEL=]PATH",
                    help="mcrender binaries, each row run once per binary (default: "
                    "target/release/mcrender, built first unless --no-build)")
    ap.add_argument("--sampler", default="independent", choices=["independent", "stratified", "sobol"],
                    help="mcrender's --sampler (Mitsuba keeps its independent sampler)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build --release first")
    ap.add_argument("--backends", nargs="+", default=["bvh8"], choices=["bvh8", "embree"],
                    help="mcrender acceleration backends (--accel) to run each configuration with "
                    "(default bvh8; embree builds with --features embree)")
    ap.add_argument("--out", default=os.path.join(HERE, "results"), help="folder for <date>.md and .json")
    ap.add_argument("--report", metavar="RESULTS.json", default=None,
                    help="only rewrite the Markdown report of an earlier run from its JSON")
    args = ap.parse_args()
    if args.report:
        write_report(args.report)
        return
    ensure_venv()
    t_start = time.perf_counter()
    load_start = " / ".join(f"{x:.2f}" for x in os.getloadavg())

    # ---- mcrender binary (copied so that a concurrent build cannot swap it mid-run)
    if not args.binary and not args.no_build:
        features = ["--features", "embree"] if "embree" in args.backends else []
        log(" ".join(["cargo build --release -p mcrender-cli", *features]))
        subprocess.run(["cargo", "build", "--release", "-p", "mcrender-cli", *features], cwd=ROOT,
                       check=True)
    binaries = {}
    for entry in args.binary or [os.path.join(ROOT, "target", "release", "mcrender")]:
        label, _, path = entry.rpartition("=")
        label = label or os.path.basename(os.path.dirname(os.path.abspath(path)))
        if not os.path.exists(path):
            sys.exit(f"no mcrender binary at {path}: run `cargo build --release` first")
        if label in binaries:
            sys.exit(f"two binaries labelled `{label}`: name them, e.g. --binary a={path}")
        binaries[label] = path
    tmp = tempfile.mkdtemp(prefix="mcrender_bench_")
    frozen = {}
    for label, path in binaries.items():
        frozen[label] = os.path.join(tmp, f"mcrender-{label}")
        shutil.copy2(path, frozen[label])
    mc_version = subprocess.run([next(iter(frozen.values())), "--version"], capture_output=True,
                                text=True).stdout.strip()

    # ---- Mitsuba variant
    variant, note = args.variant, ""
    llvm = os.environ.get("DRJIT_LIBLLVM_PATH") or (LLVM19 if os.path.exists(LLVM19) else None)
    if variant == "auto":
        if llvm:
            variant = "llvm_ad_rgb"
        else:
            variant = "scalar_rgb"
            note = ("libllvm19 not found, fell back to scalar_rgb (about 3x slower than llvm_ad_rgb here); "
                    "`apt-get install libllvm19` for the LLVM variant")
            log("WARNING: " + note)
    if variant.startswith("llvm") and llvm:
        os.environ["DRJIT_LIBLLVM_PATH"] = llvm
    import numpy as np
    import drjit as dr
    import mitsuba as mi
    try:
        mi.set_variant(variant)
        if variant.startswith("llvm"):
            mi.load_dict({"type": "scene"})  # initialises the LLVM backend
    except Exception as e:  # noqa: BLE001
        if args.variant != "auto":
            raise
        note = f"{variant} failed ({e}); fell back to scalar_rgb"
        log("WARNING: " + note)
        variant = "scalar_rgb"
        mi.set_variant(variant)
    mi.set_log_level(mi.LogLevel.Warn)
    mits = Mitsuba(mi, variant)
    mc = McRender(frozen, tmp, args.sampler, args.backends)

    # ---- references
    refs = {p: np.array(mi.Bitmap(p), dtype=np.float64)[..., :3] for p in (REF_GI, REF_DIRECT, REF_EMITTER)}
    for p in (REF_GI, REF_DIRECT):
        mean = refs[p].reshape(-1, 3).mean(axis=0)
        if not mean[0] > mean[1] > mean[2]:
            sys.exit(f"{p}: unexpected channel means {mean} (channel order?)")
    keep = ~np.any(refs[REF_EMITTER] > 0, axis=2)

    quick = args.quick
    reps = args.reps or (2 if quick else 3)
    scale = 0.25 if quick else 1.0
    cases = [c for c in CASES if args.only is None or c["key"] in args.only]
    results = []
    try:
        for case in cases:
            log(f"=== {case['key']}: {case['title']} ===")
            results.append(run_case(case, mits, mc, refs, keep, scale, reps))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    info = dict(date=datetime.date.today().isoformat(), nproc=os.cpu_count(), cpu=cpu_model(),
                mem=f"{os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES') / 2**30:.0f} GiB RAM",
                os=f"{platform.system()} {platform.release()}",
                load_start=load_start, load_end=" / ".join(f"{x:.2f}" for x in os.getloadavg()),
                mitsuba=mi.__version__, drjit=dr.__version__, variant=variant, variant_note=note,
                mcrender_version=mc_version, git=git_state(),
                binary_profile=", ".join(f"{label}: {path}" for label, path in binaries.items()),
                mc_threads=results[0]["mcrender"][0]["threads"] if results else "?",
                quick=quick, reps=reps, mi_reps=1 + reps, sampler=args.sampler,
                emitter_px=int((~keep).sum()), total_seconds=time.perf_counter() - t_start)
    os.makedirs(args.out, exist_ok=True)
    stem = (info["date"] + ("-quick" if quick else "")
            + ("" if args.sampler == "independent" else f"-{args.sampler}"))
    path = os.path.join(args.out, stem + ".json")
    with open(path, "w") as f:
        json.dump(dict(info=info, results=results), f, indent=1)
    write_report(path)


def write_report(json_path):
    """Markdown report from the raw numbers: stdout and <stem>.md beside the JSON."""
    d = json.load(open(json_path))
    md = report(d["results"], d["info"])
    print(md)
    md_path = os.path.splitext(json_path)[0] + ".md"
    with open(md_path, "w") as f:
        f.write(md)
    log(f"wrote {md_path} (from {os.path.basename(json_path)})")


if __name__ == "__main__":
    main()
