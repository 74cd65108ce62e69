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
  of ``load()`` + ``render()`` in Python (which writes no file);
- *outside the loop*: end to end less the render loop — what each front end
  adds (process start, loading, the BVH build, the EXR or the arrays).

Wall times on a shared machine move by several per cent between runs;
``--callgrind`` also counts, under valgrind, the instructions of the render
loop (``render::renderer::render_tile``) of both front ends on a small render
(64², 16 spp, one thread), which repeat to the last digit.

    python3 python/bench/overhead.py [--seconds 1] [--repeats 7] [--cli target/release/mcrender] [--callgrind]
"""

import argparse
import json
import os
import pathlib
import re
import statistics
import subprocess
import sys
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


def callgrind(command, directory):
    """Instructions executed inside `render_tile` by `command` under callgrind."""
    out = directory / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    "--toggle-collect=*render_tile*", *command], check=True, capture_output=True)
    summary = re.search(r"^summary:\s+(\d+)", out.read_text(errors="replace"), re.MULTILINE)
    return int(summary.group(1))


def instruction_counts(cli, directory):
    """The render loop's instructions: (command line, Python)."""
    small = ["--spp", "16", "--threads", "1", "-D", "res=64"]
    ours = callgrind([str(cli), "render", *small, "-o", str(directory / "cg.exr")], directory)
    code = "import mcrender; mcrender.load(None, res=64).render(spp=16, threads=1)"
    theirs = callgrind([sys.executable, "-c", code], directory)
    return ours, theirs


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="target length of one render")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cli", type=pathlib.Path, default=REPO / "target" / "release" / "mcrender")
    parser.add_argument("--callgrind", action="store_true", help="also count the render loop's instructions")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = pathlib.Path(tmp)
        _, probe = cli_render(args.cli, 4, 0, directory)
        spp = max(1, round(4 * args.seconds / probe))
        python_render(1, 0)  # warm the module
        cli_runs, python_runs = [], []
        for k in range(args.repeats):
            # Alternating which goes first, so that neither always follows the other.
            order = [(cli_runs, lambda: cli_render(args.cli, spp, k, directory)),
                     (python_runs, lambda: python_render(spp, k))]
            for runs, run in order[:: 1 if k % 2 == 0 else -1]:
                runs.append(run())
        counts = instruction_counts(args.cli, directory) if args.callgrind else None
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
    pairs = sorted(p[1] / c[1] for c, p in zip(cli_runs, python_runs))
    q = statistics.quantiles(pairs, n=4) if len(pairs) > 1 else [pairs[0]] * 3
    print(f"| render loop, ratio of each pair: median (quartiles) | | | {q[1]:.4f} ({q[0]:.4f}–{q[2]:.4f}) |")
    outside = [statistics.median(w - r for w, r in runs) for runs in (cli_runs, python_runs)]
    print(f"| outside the loop (s) | {outside[0]:.3f} | {outside[1]:.3f} | |")
    if counts:
        c, p = counts
        print(f"| render-loop instructions, 64² × 16 spp | {c:,} | {p:,} | {p / c:.6f} |")
    print()
    print(f"load average during the run: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
