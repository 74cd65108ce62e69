#!/usr/bin/env python3
"""Instructions per sample of the render loop, counted by callgrind: a
load-independent throughput benchmark (wall-clock rates on a shared 2-core
machine swing by 30 % between runs; instruction counts repeat to the last
digit).

    cargo build --release
    python3 bench/instructions.py [--bin target/release/mcrender] [--accel bvh8]
                                  [--cases light-area,mis,path] [--json OUT.json]
                                  [--breakdown]

Every case renders the Cornell box (crates/render/tests/data/cornell-box/
scene.xml) at 64x64 x 16 spp on one thread under valgrind's callgrind and
divides the instructions of `render::renderer::render_tile` (everything a
sample costs: camera ray, tracing, shading, film) by the samples. Scene
loading, the BVH build and the image output are outside that function and
are left out. Needs valgrind.

`--breakdown` also splits each sample's instructions by where they go, from
the callers' inclusive costs in callgrind's call tree (see `PARTS`).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENE = os.path.join(ROOT, "crates", "render", "tests", "data", "cornell-box", "scene.xml")
RESOLUTION, SPP = 64, 16

CASES = {
    "light-area": ["--integrator", "direct", "--strategy", "light-area"],
    "light-solid-angle": ["--integrator", "direct", "--strategy", "light-solid-angle"],
    "mis": ["--integrator", "direct", "--strategy", "mis"],
    "path": ["-D", "max_depth=-1"],
    "path-d2": ["-D", "max_depth=2"],
}


# `--breakdown`: the calls each part is made of, from callgrind's call tree
# (the inclusive cost of a function's calls, summed by caller, so that what
# the compiler inlines where does not matter). Camera rays are the batch
# closest hits (with their surface points) that render_tile asks for, bounce
# rays those the integrators ask for; emitter-only rays are the direct
# integrator's direction samples and the path tracer's last segments
# (`World::emitter_hit`). "shading" is what the integrator's calls from
# render_tile spend besides their rays; "camera & streams" what render_tile
# spends besides the integrator, the camera rays and the film (ray
# generation, sample streams, batch set-up).
TILE = "render::renderer::render_tile"
# Each service by the functions it may reach the profile as, outermost first
# (the compiler inlines some of them into their callers, differently from
# build to build); the outermost one present counts.
INTERSECT = ["render::world::World::intersect_batch", "render::accel::Accel::closest_hits"]
OCCLUDED = ["render::integrator::batch::ShadowQueue::trace",
            "render::world::World::occluded_batch", "render::accel::Accel::occluded_batch",
            "render::accel::bvh8::Bvh8::occluded_batch_with"]
EMITTER = ["render::world::World::emitter_hit"]
FILM = ["render::film::FilmTile::add_samples"]
COLUMNS = ["camera rays", "bounce rays", "occlusion", "emitter-only rays", "film", "shading",
           "camera & streams"]

# callgrind_annotate --tree=caller: a function's lines ("*", one per source
# file of its inlined code) follow its callers' ("<"), each
# "cost (share)  < file:function (calls x) [object]".
CALLER = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+<\s+\S+?:(.+?) \([\d,]+x\)")
FUNCTION = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+\*\s+\S+?:(.+?)(?: \[.*)?$")


def call_tree(report):
    """{function: {caller: inclusive cost of its calls from there}} of a
    `callgrind_annotate --tree=caller --inclusive=yes` report."""
    tree, callers = {}, {}
    for line in report.splitlines():
        if m := CALLER.match(line):
            name = m.group(2)
            callers[name] = callers.get(name, 0) + int(m.group(1).replace(",", ""))
        elif m := FUNCTION.match(line):
            merged = tree.setdefault(m.group(2), {})
            for name, c in callers.items():
                merged[name] = merged.get(name, 0) + c
            callers = {}
        elif not line.strip():
            callers = {}
    return tree


def calls(tree, functions, caller=None):
    """Inclusive instructions of the calls from `caller` (or all) of the
    outermost of `functions` (a name, or nested candidates) in the profile."""
    for function in [functions] if isinstance(functions, str) else functions:
        if function in tree:
            callers = tree[function]
            return sum(c for name, c in callers.items() if caller is None or name == caller)
    return 0


def profile(binary, args, accel, sampler):
    """The call tree of one render of a case."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        image = os.path.join(tmp, "image.exr")
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary, "render",
               SCENE, *args, "--accel", accel, "--sampler", sampler, "--spp", str(SPP),
               "-D", f"res={RESOLUTION}", "--threads", "1", "-o", image]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        report = subprocess.run(["callgrind_annotate", "--tree=caller", "--inclusive=yes", out],
                                check=True, capture_output=True, text=True).stdout
    tree = call_tree(report)
    if not calls(tree, TILE):
        raise RuntimeError(f"render_tile not in the profile of: {' '.join(cmd)}")
    return tree


def breakdown(tree, samples):
    """Instructions per sample: the total and each part (see `COLUMNS`)."""
    total = calls(tree, TILE)
    camera = calls(tree, INTERSECT, TILE)
    integrator = sum(calls(tree, f, TILE) for f in tree if f.startswith("render::integrator::"))
    parts = {
        "camera rays": camera,
        "bounce rays": calls(tree, INTERSECT) - camera,
        "occlusion": calls(tree, OCCLUDED),
        "emitter-only rays": calls(tree, EMITTER),
        "film": calls(tree, FILM),
    }
    parts["shading"] = integrator - parts["bounce rays"] - parts["occlusion"] - parts[
        "emitter-only rays"]
    parts["camera & streams"] = total - integrator - camera - parts["film"]
    return total / samples, {name: c / samples for name, c in parts.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "mcrender"))
    parser.add_argument("--accel", default="bvh8")
    parser.add_argument("--sampler", default="independent")
    parser.add_argument("--cases", default="light-area,mis,path")
    parser.add_argument("--json", help="also write the numbers here")
    parser.add_argument("--breakdown", action="store_true",
                        help="also split each sample's instructions by where they go")
    a = parser.parse_args()
    samples = RESOLUTION * RESOLUTION * SPP
    columns = COLUMNS
    rows = []
    head = f"| case | instructions per sample ({a.accel}, {a.sampler}) |"
    rule = "|---|---:|"
    if a.breakdown:
        head += " " + " | ".join(columns) + " |"
        rule += "---:|" * len(columns)
    print(head)
    print(rule)
    for case in a.cases.split(","):
        if case not in CASES:
            sys.exit(f"unknown case {case!r}; known: {', '.join(CASES)}")
        per_sample, parts = breakdown(profile(a.bin, CASES[case], a.accel, a.sampler), samples)
        row = dict(case=case, accel=a.accel, sampler=a.sampler, instructions_per_sample=per_sample)
        line = f"| {case} | {per_sample:,.0f} |"
        if a.breakdown:
            row["parts"] = parts
            line += " " + " | ".join(f"{parts[c]:,.0f}" for c in columns) + " |"
        rows.append(row)
        print(line, flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
