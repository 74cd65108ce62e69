#!/usr/bin/env python3
"""Loading at the 2 M-triangle scale, side by side with Mitsuba 3.9.1 (docs/performance.md): a
generated 1001 x 1001-vertex height field (2 M triangles, with normals) written as binary PLY and as
Mitsuba `serialized`, each in a scene with a constant light; mcrender's load + BVH build (from
--stats, 1 spp at 64 x 64) against Mitsuba's load + first render (llvm_ad_rgb, 1 spp at 64 x 64), and
the peak resident memory of each process.

  bench/.venv/bin/python bench/load_2m.py [MCRENDER] [--runs N]     (needs numpy, mitsuba==3.9.1)"""
import json, os, struct, subprocess, sys, tempfile, time, zlib
import numpy as np

N = 1001
HERE = os.path.dirname(os.path.abspath(__file__))
exe = next((a for a in sys.argv[1:] if not a.startswith("--") and not a.isdigit()),
           os.path.join(HERE, "..", "target", "release", "mcrender"))
runs = int(sys.argv[sys.argv.index("--runs") + 1]) if "--runs" in sys.argv else 3


def mesh():
    x, y = np.meshgrid(np.linspace(-1, 1, N), np.linspace(-1, 1, N))
    z = 0.1 * np.sin(8 * x) * np.cos(6 * y)
    p = np.stack([x, y, z], -1).reshape(-1, 3).astype(np.float32)
    dzdx = 0.8 * np.cos(8 * x) * np.cos(6 * y)
    dzdy = -0.6 * np.sin(8 * x) * np.sin(6 * y)
    n = np.stack([-dzdx, -dzdy, np.ones_like(x)], -1).reshape(-1, 3)
    n = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    i = np.arange(N * N).reshape(N, N)
    a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, 1:], i[1:, :-1]
    f = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return p, n, f.astype(np.uint32)


def write_ply(path, p, n, f):
    with open(path, "wb") as out:
        out.write(b"ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                  b"property float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face %d\n"
                  b"property list uchar int vertex_indices\nend_header\n" % (len(p), len(f)))
        out.write(np.concatenate([p, n], 1).astype("<f4").tobytes())
        faces = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
        faces["n"], faces["i"] = 3, f
        out.write(faces.tobytes())


def write_serialized(path, p, n, f):
    body = struct.pack("<I", 0x1 | 0x1000) + b"grid\0" + struct.pack("<QQ", len(p), len(f))
    body += p.astype("<f4").tobytes() + n.astype("<f4").tobytes() + f.astype("<u4").tobytes()
    with open(path, "wb") as out:
        out.write(struct.pack("<HH", 0x041C, 4) + zlib.compress(body, 6) + struct.pack("<QI", 0, 1))


def scene(shape, filename):
    return f"""<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="2"/></integrator>
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, -3, 2" target="0, 0, 0" up="0, 0, 1"/></transform>
    <sampler type="independent"><integer name="sample_count" value="1"/></sampler>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="64"/><rfilter type="box"/></film>
  </sensor>
  <emitter type="constant"/>
  <shape type="{shape}"><string name="filename" value="{filename}"/></shape>
</scene>"""


MITSUBA = r"""
import os, resource, sys, time
os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
import mitsuba as mi
mi.set_variant("llvm_ad_rgb")
t0 = time.perf_counter(); scene = mi.load_file(sys.argv[1]); t1 = time.perf_counter()
mi.render(scene, spp=1).numpy(); t2 = time.perf_counter()
print(t1 - t0, t2 - t1, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def ours(path, tmp):
    stats, peak = os.path.join(tmp, "s.json"), os.path.join(tmp, "peak.txt")
    t = time.perf_counter()
    subprocess.run(["/usr/bin/time", "-f", "%M", "-o", peak, exe, "render", path, "--spp", "1",
                    "-o", os.path.join(tmp, "o.exr"), "--stats", stats], check=True, capture_output=True)
    wall = time.perf_counter() - t
    s = json.load(open(stats))["seconds"]
    return s["load"], s["bvh_build"], wall, int(open(peak).read().split()[-1]) / 1024


def theirs(path):
    out = subprocess.run([sys.executable, "-c", MITSUBA, path], check=True, capture_output=True, text=True)
    load, render, rss = map(float, out.stdout.split())
    return load, render, rss


tmp = tempfile.mkdtemp(prefix="load2m-")
p, n, f = mesh()
print(f"{len(p)} vertices, {len(f)} triangles", flush=True)
write_ply(os.path.join(tmp, "grid.ply"), p, n, f)
write_serialized(os.path.join(tmp, "grid.serialized"), p, n, f)
for shape, name in [("ply", "grid.ply"), ("serialized", "grid.serialized")]:
    path = os.path.join(tmp, shape + ".xml")
    open(path, "w").write(scene(shape, name))
    # Each in a fresh process; the minimum over runs (the peak memory of the last).
    a = min((ours(path, tmp) for _ in range(runs)), key=lambda r: r[0] + r[1])
    b = min((theirs(path) for _ in range(runs)), key=lambda r: r[0] + r[1])
    print(f"{shape}: mcrender load {a[0]:.2f} s + BVH {a[1]:.2f} s (whole run {a[2]:.2f} s), peak {a[3]:.0f} MB | "
          f"Mitsuba load {b[0]:.2f} s + first render {b[1]:.2f} s, peak {b[2]:.0f} MB", flush=True)
