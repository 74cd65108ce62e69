#!/usr/bin/env python3
"""Convergence of the samplers: RMSE and relMSE against spp (1, 2, 4, ... 256)
for independent, stratified and sobol, with the direct integrator's MIS, on
scenes/sphere-light and on the built-in Cornell box (64x64).

    cargo build --release
    python3 bench/samplers.py [--out target/samplers] [--spp 256]

For every scene: a reference rendered with Sobol at 64x (sphere light) or 32x
(Cornell) the budget under another seed (its error is far below the compared
ones); then `mcrender compare --strategies mis --samplers
independent,stratified,sobol --spp 256` (one progressive render each,
snapshots at powers of two: the lab's convergence plot and table). A
progressive stratified render is stratified over all 256 strata only at its
last snapshot, so its curve says little: stratified is also rendered
separately at every N (strata over N), and its slope is fitted to those.

Prints a Markdown table (fitted RMSE slope, RMSE and relMSE at the last spp)
and writes it with the raw numbers to OUT/samplers.md and OUT/samplers.json.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

SCENES = [
    dict(key="sphere-light", title="scenes/sphere-light (33x33)",
         args=["scenes/sphere-light/scene.xml"], ref_factor=64),
    dict(key="cornell", title="built-in Cornell box, direct (64x64)",
         args=["-D", "res=64"], ref_factor=32),
]
SAMPLERS = ["independent", "stratified", "sobol"]
REFERENCE_SEED = "777"


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(binary, args):
    log("  $ mcrender " + " ".join(args))
    subprocess.run([binary] + args, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)


def slope(points):
    """Least-squares slope of log y against log x."""
    logs = [(math.log(x), math.log(y)) for x, y in points if x > 0 and y > 0]
    n = len(logs)
    mx = sum(p[0] for p in logs) / n
    my = sum(p[1] for p in logs) / n
    sxx = sum((p[0] - mx) ** 2 for p in logs)
    return sum((p[0] - mx) * (p[1] - my) for p in logs) / sxx


def measure(binary, scene, out, spp):
    d = os.path.join(out, scene["key"])
    os.makedirs(d, exist_ok=True)
    ref = os.path.join(d, "reference.exr")
    if not os.path.exists(ref):
        run(binary, ["render"] + scene["args"] + [
            "--integrator", "direct", "--strategy", "mis", "--sampler", "sobol",
            "--spp", str(spp * scene["ref_factor"]), "--seed", REFERENCE_SEED, "-o", ref])
    cmp_dir = os.path.join(d, "compare")
    run(binary, ["compare"] + scene["args"] + [
        "--strategies", "mis", "--samplers", ",".join(SAMPLERS), "--spp", str(spp),
        "--reference", ref, "--out", cmp_dir])
    table = json.load(open(os.path.join(cmp_dir, "table.json")))
    series = {}
    for sampler in SAMPLERS:
        points = table["convergence"][f"mis+{sampler}"]["points"]
        series[sampler] = [(p["spp"], p["rmse"], p["relmse"]) for p in points]
    # Stratified at every N separately: strata over N.
    separate = []
    n = 1
    while n <= spp:
        sdir = os.path.join(d, f"stratified-{n}")
        run(binary, ["compare"] + scene["args"] + [
            "--strategies", "mis", "--samplers", "stratified", "--spp", str(n),
            "--reference", ref, "--out", sdir])
        row = json.load(open(os.path.join(sdir, "table.json")))["rows"][0]
        separate.append((n, row["rmse"], row["relmse"]))
        n *= 2
    series["stratified (separate renders)"] = separate
    return dict(scene=scene["title"], dir=cmp_dir, series=series)


def report(results):
    lines = ["| scene | sampler | RMSE slope | RMSE at the last spp | relMSE at the last spp |",
             "|---|---|---:|---:|---:|"]
    for r in results:
        for name, points in r["series"].items():
            last = points[-1]
            fitted = slope([(p[0], p[1]) for p in points])
            lines.append(f"| {r['scene']} | {name} | {fitted:+.3f} | {last[1]:.3e} "
                         f"({last[0]} spp) | {last[2]:.3e} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "samplers"))
    ap.add_argument("--only", choices=[s["key"] for s in SCENES], help="one scene")
    ap.add_argument("--spp", type=int, default=256, help="the last spp (a power of two)")
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "mcrender"))
    args = ap.parse_args()
    results = []
    args.out = os.path.abspath(args.out)
    for scene in SCENES:
        if args.only and scene["key"] != args.only:
            continue
        log(scene["title"])
        results.append(measure(args.binary, scene, args.out, args.spp))
    text = report(results)
    print(text, end="")
    with open(os.path.join(args.out, "samplers.md"), "w") as f:
        f.write(text)
    with open(os.path.join(args.out, "samplers.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
