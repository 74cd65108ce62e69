#!/usr/bin/env python3
"""Mitsuba 3.9.1 references for crates/render/tests/mitsuba_renders.rs: one
scene per BSDF case (a sphere of the BSDF on a grey diffuse plane, under a
rectangular area light and a constant background; 32x32, box filter, path
tracer with max_depth -1), written as renders/<case>.xml, rendered by
Mitsuba (llvm_ad_rgb) in PASSES passes of SPP samples with distinct seeds,
and stored as renders/<case>.exr (the mean of the passes) and
renders/<case>_var.exr (the variance of that mean: the passes' sample
variance / PASSES). Our test loads the very same XML files.

    python3 crates/render/tests/data/bsdfs/make_renders.py [case ...]

Takes ~2 minutes on 2 cores. Needs mitsuba==3.9.1 and numpy (Dr.Jit's LLVM
backend: DRJIT_LIBLLVM_PATH, set below as shared/tools/mitsuba/mlib.py does).
"""
import os
import sys
import time

LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM19):
    os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19

import mitsuba as mi  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "renders")
PASSES, SPP = 16, 1024

# name -> the sphere's <bsdf> (two parameter sets per model)
CASES = {
    "conductor_au": '<bsdf type="conductor"><string name="material" value="Au"/></bsdf>',
    "conductor_eta_k": '<bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/>'
    '<rgb name="k" value="3.9, 2.4, 2.1"/><rgb name="specular_reflectance" value="0.9, 0.8, 1.0"/></bsdf>',
    "roughconductor_ggx_cu": '<bsdf type="roughconductor"><string name="material" value="Cu"/>'
    '<string name="distribution" value="ggx"/><float name="alpha" value="0.2"/></bsdf>',
    "roughconductor_beckmann_al": '<bsdf type="roughconductor"><string name="material" value="Al"/>'
    '<float name="alpha" value="0.3"/></bsdf>',
    "dielectric_bk7": '<bsdf type="dielectric"/>',
    "dielectric_water_tinted": '<bsdf type="dielectric"><string name="int_ior" value="water"/>'
    '<rgb name="specular_transmittance" value="0.9, 0.6, 0.3"/></bsdf>',
    "thindielectric_bk7": '<bsdf type="thindielectric"/>',
    "thindielectric_tinted": '<bsdf type="thindielectric"><float name="int_ior" value="1.8"/>'
    '<rgb name="specular_reflectance" value="0.5, 0.8, 1.0"/></bsdf>',
    "roughdielectric_beckmann": '<bsdf type="roughdielectric"><float name="alpha" value="0.1"/></bsdf>',
    "roughdielectric_ggx_water": '<bsdf type="roughdielectric"><string name="distribution" value="ggx"/>'
    '<float name="alpha" value="0.4"/><string name="int_ior" value="water"/>'
    '<rgb name="specular_transmittance" value="0.8, 0.9, 0.5"/></bsdf>',
    "plastic_default": '<bsdf type="plastic"/>',
    "plastic_nonlinear": '<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.8, 0.2, 0.1"/>'
    '<float name="int_ior" value="1.9"/><boolean name="nonlinear" value="true"/></bsdf>',
    "roughplastic_beckmann": '<bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.1, 0.3, 0.7"/></bsdf>',
    "roughplastic_ggx_nonlinear": '<bsdf type="roughplastic"><string name="distribution" value="ggx"/>'
    '<float name="alpha" value="0.3"/><rgb name="diffuse_reflectance" value="0.7, 0.7, 0.2"/>'
    '<rgb name="specular_reflectance" value="0.6"/><boolean name="nonlinear" value="true"/></bsdf>',
    "twosided_conductor_diffuse": '<bsdf type="twosided"><bsdf type="roughconductor"><float name="alpha" value="0.3"/></bsdf>'
    '<bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.7, 0.3"/></bsdf></bsdf>',
    "bitmap_obj_uvs": '<bsdf type="diffuse"><texture type="bitmap" name="reflectance">'
    '<string name="filename" value="texture.png"/></texture></bsdf>',
    "diffuse_checkerboard": '<bsdf type="diffuse"><texture type="checkerboard" name="reflectance">'
    '<rgb name="color0" value="0.8, 0.3, 0.1"/><rgb name="color1" value="0.1, 0.3, 0.8"/>'
    '<transform name="to_uv"><scale x="6" y="3"/></transform></texture></bsdf>',
}

# Shapes some cases add: an OBJ quad behind the sphere whose texture
# coordinates (vt) map texture.png onto it rotated and mirrored.
EXTRA = {
    "bitmap_obj_uvs": """<shape type="obj"><string name="filename" value="quad.obj"/>
        <bsdf type="diffuse"><texture type="bitmap" name="reflectance">
            <string name="filename" value="texture.png"/><string name="filter_type" value="nearest"/>
        </texture></bsdf>
    </shape>""",
}

QUAD_OBJ = """# a vertical quad behind the sphere, its uvs a quarter turn and a mirror
v -1.2 0 -0.9
v 1.2 0 -0.9
v 1.2 1.6 -0.9
v -1.2 1.6 -0.9
vt 0.1 0.0
vt 0.1 1.0
vt 1.0 1.0
vt 1.0 0.3
vn 0 0 1
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""


def write_texture(path):
    """A 4x4 sRGB PNG of distinct colours (no two texels alike)."""
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    rgb = np.stack([(i + 1) / 4.0, (j + 1) / 4.0, ((i + 2 * j) % 5) / 4.0], -1)
    mi.Bitmap((rgb * 255).round().astype(np.uint8), pixel_format=mi.Bitmap.PixelFormat.RGB).write(path)


SCENE = """<scene version="3.0.0">
    <!-- made by make_renders.py: a sphere of the BSDF under test on a grey plane -->
    <integrator type="path"><integer name="max_depth" value="-1"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="35"/>
        <transform name="to_world"><lookat origin="0, 1.6, 3.6" target="0, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
        <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/>
            <rfilter type="box"/></film>
    </sensor>
    <shape type="sphere"><point name="center" value="0, 0.5, 0"/><float name="radius" value="0.5"/>
        {bsdf}
    </shape>
    {extra}
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.6"/><rotate x="1" angle="90"/><translate value="0.8, 2.5, 0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="12"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.3, 0.35, 0.4"/></emitter>
</scene>
"""


def main():
    mi.set_variant("llvm_ad_rgb")
    os.makedirs(HERE, exist_ok=True)
    with open(os.path.join(HERE, "quad.obj"), "w") as f:
        f.write(QUAD_OBJ)
    write_texture(os.path.join(HERE, "texture.png"))
    names = sys.argv[1:] or list(CASES)
    for name in names:
        path = os.path.join(HERE, name + ".xml")
        with open(path, "w") as f:
            f.write(SCENE.format(spp=SPP, bsdf=CASES[name], extra=EXTRA.get(name, "")))
        t = time.time()
        scene = mi.load_file(path)
        passes = np.stack([np.array(mi.render(scene, seed=k, spp=SPP))[:, :, :3] for k in range(PASSES)])
        mean = passes.mean(axis=0)
        var = passes.var(axis=0, ddof=1) / PASSES
        mi.Bitmap(mean.astype(np.float32)).write(os.path.join(HERE, name + ".exr"))
        mi.Bitmap(var.astype(np.float32)).write(os.path.join(HERE, name + "_var.exr"))
        print(f"{name}: mean {mean.mean(axis=(0, 1))}, rms σ {np.sqrt(var.mean()):.2e}, "
              f"{time.time() - t:.1f} s", flush=True)


if __name__ == "__main__":
    main()
