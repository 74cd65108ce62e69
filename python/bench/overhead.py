#!/usr/bin/env python3
"""What rendering through Python costs over the command line.

Renders the built-in Cornell box with the same settings, seed and threads by
``mcrender render`` (a process: load, build, render, write the EXR) and by
``mcrender.load(None).render(...)`` (in this process), alternately, several
times, with the spp chosen so that a command-line render takes about
``--seconds``. Prints the medians and their ratios as a Markdown table with
the CPU it ran on:

- *render loop*: the render's own seconds (``stats["seconds"]["render"]``
  and the command line's ``--stats``) — the same code, so a ratio near 1;
- *end to end*: the command-line process's wall time against the wall time
  of ``load()`` + ``render()`` in Python (which writes no file).

    python3 python/bench/overhead.py [--seconds 1] [--repeats 7] [--cli target/release/mcrender]
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import mcrender

REPO = pathlib.Path(__file__).resolve().parents[2]


def cpu():
    """The CPU's model name and its widest vector instructions (lscpu)."""
    info = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    fields = dict(line.split(":", 1) for line in info.splitlines() if ":" in line)
    flags = fields.get("Flags", "").split()
    widest = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE"
    return fields.get("Model name", "?").strip(), widest, os.cpu_count()


def cli_render(cli, spp, seed, directory):
    """One command-line render: (wall seconds, render-loop seconds)."""
    stats = directory / "stats.json"
    start = time.perf_counter()
    subprocess.run([str(cli), "render", "--spp", str(spp), "--seed", str(seed), "-o", str(directory / "cli.exr"),
                    "--stats", str(stats)], check=True, capture_output=True)
    wall = time.perf_counter() - start
    return wall, json.loads(stats.read_text())["seconds"]["render"]


def python_render(spp, seed):
    """One render through Python: (wall seconds of load + render, render-loop seconds)."""
    start = time.perf_counter()
    result = mcrender.load(None).render(spp=spp, seed=seed)
    wall = time.perf_counter() - start
    return wall, result.stats["seconds"]["render"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="target length of one render")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cli", type=pathlib.Path, default=REPO / "target" / "release" / "mcrender")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = pathlib.Path(tmp)
        _, probe = cli_render(args.cli, 4, 0, directory)
        spp = max(1, round(4 * args.seconds / probe))
        python_render(1, 0)  # warm the module
        cli_runs, python_runs = [], []
        for k in range(args.repeats):
            cli_runs.append(cli_render(args.cli, spp, k, directory))
            python_runs.append(python_render(spp, k))
    model, vector, cores = cpu()
    median = lambda runs, i: statistics.median(r[i] for r in runs)
    print(f"CPU: {model} ({vector}, {cores} logical cores); Cornell box 256², path tracing, {spp} spp, "
          f"{args.repeats} alternating repetitions, medians")
    print()
    print("| | command line | Python | Python / command line |")
    print("|---|---:|---:|---:|")
    for label, i in [("render loop (s)", 1), ("end to end (s)", 0)]:
        c, p = median(cli_runs, i), median(python_runs, i)
        print(f"| {label} | {c:.3f} | {p:.3f} | {p / c:.4f} |")


if __name__ == "__main__":
    main()
