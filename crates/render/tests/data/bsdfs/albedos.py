#!/usr/bin/env python3
"""Directional albedos of Mitsuba 3.9.1's `roughconductor` with F = 1
(`material` "none": a mirror's Fresnel), by quadrature of its `eval`, for
the white furnace of crates/render/tests/material.rs:

    bench/.venv/bin/python crates/render/tests/data/bsdfs/albedos.py

Prints `(distribution, alpha, cos θo, albedo)` rows. Quadrature: θi in
[0, π/2] in 0.25° panels and φi in 0.5° panels, 5-point Gauss-Legendre in
each; Mitsuba's eval includes the cosine, so the sum is the albedo.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "../../../../../../shared/tools/mitsuba"))
import mlib  # noqa: E402,F401  (points Dr.Jit at LLVM 19)
import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402
import numpy as np  # noqa: E402

mi.set_variant("llvm_ad_rgb")

x5, w5 = np.polynomial.legendre.leggauss(5)


def nodes(panels, extent):
    h = extent / panels
    x = (np.arange(panels)[:, None] + 0.5 + 0.5 * x5[None, :]) * h
    w = np.broadcast_to(0.5 * h * w5[None, :], x.shape)
    return x.ravel(), w.ravel()


theta, wt = nodes(360, np.pi / 2)
phi, wp = nodes(720, 2 * np.pi)
T, P = np.meshgrid(theta, phi, indexing="ij")
W = (wt[:, None] * wp[None, :]) * np.sin(T)
d = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)

for dist in ["ggx", "beckmann"]:
    for alpha in [0.1, 0.3, 0.6, 1.0]:
        bsdf = mi.load_dict({"type": "roughconductor", "distribution": dist, "alpha": alpha})
        for mu in [1.0, 0.7, 0.3, 0.1]:
            si = mi.SurfaceInteraction3f()
            si.wi = mi.Vector3f(float(np.sqrt(1 - mu * mu)), 0.0, float(mu))
            wo = mi.Vector3f(*(mi.Float(d[:, k].astype(np.float32)) for k in range(3)))
            value = bsdf.eval(mi.BSDFContext(), si, wo)
            f = np.array(value.x)
            print(f"    ({dist!r}, {alpha}, {mu}, {float((f * W.ravel()).sum()):.6f}),")
