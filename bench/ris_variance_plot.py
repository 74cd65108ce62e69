#!/usr/bin/env python3
"""The plot of docs/comparisons.md's "variance against M": runs the test
`ris_variance_falls_as_the_candidates_grow` (crates/render/tests/
direct_closed_forms.rs), reads the per-sample variances it prints for
M = 1 … 64 light candidates, and writes docs/images/ris-variance-vs-m.svg
(log-log, with the 1/M line through M = 1 for scale). No dependencies.

    python3 bench/ris_variance_plot.py
"""
import math
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "images", "ris-variance-vs-m.svg")

output = subprocess.run(
    ["cargo", "test", "--release", "-p", "mcrender-render", "--test", "direct_closed_forms",
     "ris_variance_falls_as_the_candidates_grow", "--", "--nocapture"],
    cwd=ROOT, check=True, capture_output=True, text=True).stdout
points = [(int(m), float(v)) for m, v in
          re.findall(r"ris\s+(\d+) light candidates: per-sample variance \(green\) (\S+)", output)]
assert points, "the test printed no variances:\n" + output

W, H, PAD = 520, 340, 60
ms = [m for m, _ in points]
vs = [v for _, v in points]
lo = 10 ** math.floor(math.log10(min(vs) * 0.8))
hi = 10 ** math.ceil(math.log10(max(vs) * 1.2))


def x(m):
    return PAD + (W - 2 * PAD) * math.log(m / ms[0]) / math.log(ms[-1] / ms[0])


def y(v):
    return H - PAD - (H - 2 * PAD) * math.log(v / lo) / math.log(hi / lo)


svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       f'<rect width="{W}" height="{H}" fill="white"/>',
       f'<line x1="{PAD}" y1="{H - PAD}" x2="{W - PAD}" y2="{H - PAD}" stroke="black"/>',
       f'<line x1="{PAD}" y1="{PAD}" x2="{PAD}" y2="{H - PAD}" stroke="black"/>']
for m in ms:
    svg.append(f'<text x="{x(m):.1f}" y="{H - PAD + 16}" text-anchor="middle">{m}</text>')
decade = lo
while decade <= hi * 1.0001:
    svg.append(f'<text x="{PAD - 6}" y="{y(decade) + 4:.1f}" text-anchor="end">{decade:.0e}</text>')
    svg.append(f'<line x1="{PAD}" y1="{y(decade):.1f}" x2="{W - PAD}" y2="{y(decade):.1f}" stroke="#ddd"/>')
    decade *= 10
ideal = " ".join(f"{x(m):.1f},{y(max(vs[0] / m, lo)):.1f}" for m in ms)
svg.append(f'<polyline points="{ideal}" fill="none" stroke="#999" stroke-dasharray="4 3"/>')
line = " ".join(f"{x(m):.1f},{y(v):.1f}" for m, v in points)
svg.append(f'<polyline points="{line}" fill="none" stroke="#c33" stroke-width="2"/>')
for m, v in points:
    svg.append(f'<circle cx="{x(m):.1f}" cy="{y(v):.1f}" r="3" fill="#c33"/>')
svg += [f'<text x="{W / 2}" y="{H - 18}" text-anchor="middle">M, light candidates per sample</text>',
        f'<text x="16" y="{H / 2}" text-anchor="middle" transform="rotate(-90 16 {H / 2})">per-sample variance</text>',
        f'<text x="{W / 2}" y="24" text-anchor="middle">ris on a shiny plate (m = 150) under a rectangle light</text>',
        f'<text x="{W - PAD}" y="{PAD + 10}" text-anchor="end" fill="#999">dashed: 1/M</text>',
        '</svg>']
with open(OUT, "w") as f:
    f.write("\n".join(svg) + "\n")
print("wrote", OUT)
for m, v in points:
    print(f"M = {m:2d}: {v:.4e}")
