#!/usr/bin/env python3
"""Mitsuba 3.9.1 references for the camera, crop, filter and shape tests (crates/render/tests/cameras.rs):
the Cornell box of crates/render/tests/data/cornell-box/scene.xml with another sensor or film, or
with more shapes, path
max_depth 2, 64x64, independent sampler, llvm_ad_rgb, two halves of SPP/2 spp each. Writes
tests/data/cameras/NAME.pfm (the mean, little-endian, rows bottom to top) and cameras.json (the
reference's own RMSE per image, from the halves' difference).

  python3 bench/camera_refs.py [--spp N] [--only NAME...]   (needs mitsuba==3.9.1, libLLVM 19)

--only remakes the references of those cases and keeps the others' entries in cameras.json."""
import json, os, re, sys
import numpy as np

os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
import mitsuba as mi

mi.set_variant("llvm_ad_rgb")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "crates", "render", "tests", "data")
OUT = os.path.join(DATA, "cameras")
SPP = int(sys.argv[sys.argv.index("--spp") + 1]) if "--spp" in sys.argv else 16384

LOOKAT = '<transform name="to_world"><lookat origin="0, 0, 3.9" target="0, 0, 2.9" up="0, 1, 0"/>{}</transform>'
PINHOLE = '<string name="fov_axis" value="smaller"/><float name="fov" value="39.3077"/>'
CLIP = '<float name="near_clip" value="0.001"/><float name="far_clip" value="100"/>'
# Shapes added to the box: a diffuse tube standing open on the floor (its inside, one-sided, is
# black) and an emitting one across the box, placed by p0/p1 under a turned and scaled to_world.
CYLINDERS = (
    '<shape type="cylinder"><point name="p0" x="-0.45" y="-1" z="-0.3"/><point name="p1" x="-0.45" y="-0.35" z="-0.3"/>'
    '<float name="radius" value="0.25"/><bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.3"/></bsdf></shape>'
    '<shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="1.2" y="0" z="0"/>'
    '<float name="radius" value="0.12"/><transform name="to_world"><rotate z="1" angle="-20"/><scale value="0.8"/>'
    '<translate x="-0.1" y="0.3" z="0.2"/></transform>'
    '<emitter type="area"><rgb name="radiance" value="3, 4, 5"/></emitter></shape>')
# name: (sensor type, sensor parameters, film parameters, rfilter[, shapes added])
CASES = {
    "thinlens": ("thinlens", PINHOLE + CLIP + LOOKAT.format("")
                 + '<float name="aperture_radius" value="0.1"/><float name="focus_distance" value="2.5"/>', "", "box"),
    # The view's size is to_world's scale: 2.2 wide here.
    "orthographic": ("orthographic", CLIP + LOOKAT.format("").replace(
        '<transform name="to_world">', '<transform name="to_world"><scale x="1.1" y="1.1"/>'), "", "box"),
    "principal_point": ("perspective", PINHOLE + CLIP + LOOKAT.format("")
                        + '<float name="principal_point_offset_x" value="0.15"/>'
                        + '<float name="principal_point_offset_y" value="-0.1"/>', "", "box"),
    "default_fov": ("perspective", CLIP + LOOKAT.format(""), "", "box"),
    "crop_gaussian": ("perspective", PINHOLE + CLIP + LOOKAT.format(""),
                      '<integer name="crop_offset_x" value="8"/><integer name="crop_offset_y" value="20"/>'
                      '<integer name="crop_width" value="40"/><integer name="crop_height" value="24"/>', "gaussian"),
    "tent": ("perspective", PINHOLE + CLIP + LOOKAT.format(""), "", "tent"),
    "mitchell": ("perspective", PINHOLE + CLIP + LOOKAT.format(""), "", "mitchell"),
    "lanczos": ("perspective", PINHOLE + CLIP + LOOKAT.format(""), "", "lanczos"),
    "cylinders": ("perspective", PINHOLE + CLIP + LOOKAT.format(""), "", "box", CYLINDERS),
}


def scene_text(ty, sensor, film, rfilter, shapes=""):
    text = open(os.path.join(DATA, "cornell-box", "scene.xml")).read()
    start, end = text.index("<sensor"), text.index("</sensor>") + len("</sensor>")
    return text[:start] + (
        f'<sensor type="{ty}">{sensor}<sampler type="independent"><integer name="sample_count" value="$spp"/>'
        f'</sampler><film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="64"/>'
        f'<string name="component_format" value="float32"/>{film}<rfilter type="{rfilter}"/></film></sensor>'
    ) + text[end:].replace("</scene>", shapes + "</scene>")


def write_pfm(path, image):
    h, w, _ = image.shape
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        f.write(np.flipud(image).astype("<f4").tobytes())


os.makedirs(OUT, exist_ok=True)
ONLY = sys.argv[sys.argv.index("--only") + 1:] if "--only" in sys.argv else list(CASES)
META = os.path.join(OUT, "cameras.json")
meta = json.load(open(META))["cases"] if "--only" in sys.argv else {}
for name, case in CASES.items():
    if name not in ONLY:
        continue
    scene = mi.load_string(scene_text(*case), spp=SPP // 2, max_depth=2)
    halves = [np.array(mi.render(scene, spp=SPP // 2, seed=s), dtype=np.float64)[:, :, :3] for s in (1, 2)]
    mean = (halves[0] + halves[1]) / 2
    rmse = float(np.sqrt(np.mean(((halves[0] - halves[1]) / 2) ** 2)))
    write_pfm(os.path.join(OUT, name + ".pfm"), mean.astype(np.float32))
    meta[name] = {"spp": SPP, "rmse": rmse, "mean": [float(x) for x in mean.mean(axis=(0, 1))],
                  "size": [mean.shape[1], mean.shape[0]]}
    print(name, meta[name], flush=True)
json.dump({"mitsuba": mi.__version__, "variant": "llvm_ad_rgb", "cases": meta},
          open(META, "w"), indent=1)
