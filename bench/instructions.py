#!/usr/bin/env python3
"""Instructions per sample of the render loop, counted by callgrind: a
load-independent throughput benchmark (wall-clock rates on a shared 2-core
machine swing by 30 % between runs; instruction counts repeat to the last
digit).

    cargo build --release
    python3 bench/instructions.py [--bin target/release/mcrender] [--accel bvh8]
                                  [--cases light-area,mis,path] [--json OUT.json]

Every case renders the Cornell box (crates/render/tests/data/cornell-box/
scene.xml) at 64x64 x 16 spp on one thread under valgrind's callgrind and
divides the instructions of `render::renderer::render_tile` (everything a
sample costs: camera ray, tracing, shading, film) by the samples. Scene
loading, the BVH build and the image output are outside that function and
are left out. Needs valgrind.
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


def instructions(binary, args, accel, sampler):
    """Instructions in render_tile for one render of a case."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "callgrind.out")
        image = os.path.join(tmp, "image.exr")
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", binary, "render",
               SCENE, *args, "--accel", accel, "--sampler", sampler, "--spp", str(SPP),
               "-D", f"res={RESOLUTION}", "--threads", "1", "-o", image]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        report = subprocess.run(["callgrind_annotate", "--inclusive=yes", out], check=True,
                                capture_output=True, text=True).stdout
    for line in report.splitlines():
        if re.search(r"render::renderer::render_tile \[", line):
            return int(line.split()[0].replace(",", ""))
    raise RuntimeError(f"render_tile not in the profile of: {' '.join(cmd)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "mcrender"))
    parser.add_argument("--accel", default="bvh8")
    parser.add_argument("--sampler", default="independent")
    parser.add_argument("--cases", default="light-area,mis,path")
    parser.add_argument("--json", help="also write the numbers here")
    a = parser.parse_args()
    samples = RESOLUTION * RESOLUTION * SPP
    rows = []
    print(f"| case | instructions per sample ({a.accel}, {a.sampler}) |")
    print("|---|---:|")
    for case in a.cases.split(","):
        if case not in CASES:
            sys.exit(f"unknown case {case!r}; known: {', '.join(CASES)}")
        per_sample = instructions(a.bin, CASES[case], a.accel, a.sampler) / samples
        rows.append(dict(case=case, accel=a.accel, sampler=a.sampler,
                         instructions_per_sample=per_sample))
        print(f"| {case} | {per_sample:,.0f} |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
