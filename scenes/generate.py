#!/usr/bin/env python3
"""Writes the generated example scenes (Mitsuba 3 XML) next to this script:

    veach-mis/scene.xml    Veach's MIS test (Veach & Guibas 1995, fig. 8): four
                           Blinn-Phong plates of increasing exponent reflecting four
                           sphere lights of equal power and decreasing size.
    many-lights/scene.xml  one large rectangle light and 100 small sphere lights
                           over a diffuse floor: light picking and allocation.
    sky/scene.xml, sky.pfm two diffuse spheres on a floor under a procedural
                           latitude-longitude sky (128 × 64) whose 2 × 2-texel sun
                           carries most of the light: environment-map sampling.
    sky/glossy.xml         the same with Blinn-Phong balls (exponents 40 and 400):
                           products of a glossy lobe and a peaked sky.
    lanterns/scene.xml,    10 000 small emissive triangles of varied size, orientation
    lanterns/*.ply         and radiance (four meshes: four colours and strengths) over a
                           20 × 20 floor: the light BVH against power picking.

Run `python3 scenes/generate.py`; the outputs are committed, this is how they were made.
"""
import math
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def add(a, b): return [a[i] + b[i] for i in range(3)]
def scale(a, s): return [x * s for x in a]
def dot(a, b): return sum(a[i] * b[i] for i in range(3))
def norm(a): return scale(a, 1.0 / math.sqrt(dot(a, a)))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def matrix(cols, origin):
    """to_world with the given column vectors (x, y, z axes) and origin, row-major."""
    rows = [[cols[0][r], cols[1][r], cols[2][r], origin[r]] for r in range(3)] + [[0, 0, 0, 1]]
    return " ".join(f"{v:.6g}" for row in rows for v in row)


def veach():
    camera, target = [0.0, 2.0, 15.0], [0.0, -2.0, 2.5]
    lights = [  # x, radius, radiance: equal power (L r^2 ~ 1)
        (-3.75, 0.0333, 901.8), (-1.25, 0.1, 100.0), (1.25, 0.3, 11.11), (3.75, 0.9, 1.2346)]
    light_y, light_z = 0.5, -2.0
    plates = [  # centre, Blinn-Phong exponent: from rough (front) to sharp (back)
        ([0.0, -3.3, 4.0], 100.0), ([0.0, -2.7, 2.6], 500.0),
        ([0.0, -2.1, 1.2], 2500.0), ([0.0, -1.5, -0.2], 10000.0)]
    out = ['<scene version="3.0.0">',
           '    <default name="spp" value="64"/>',
           '    <default name="res" value="384"/>',
           '    <default name="strategy" value="mis"/>',
           '    <integrator type="direct">',
           '        <string name="strategy" value="$strategy"/>',
           '    </integrator>',
           '    <sensor type="perspective">',
           '        <float name="fov" value="38"/>',
           '        <transform name="to_world">',
           f'            <lookat origin="{",".join(map(str, camera))}" target="{",".join(map(str, target))}" up="0,1,0"/>',
           '        </transform>',
           '        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>',
           '        <film type="hdrfilm">',
           '            <integer name="width" value="$res"/>',
           '            <integer name="height" value="$res"/>',
           '            <rfilter type="box"/>',
           '        </film>',
           '    </sensor>']
    light_centre = [0.0, light_y, light_z]
    for i, (centre, exponent) in enumerate(plates):
        # Tilt each plate so that it mirrors the row of lights towards the camera.
        n = norm(add(norm(sub(camera, centre)), norm(sub(light_centre, centre))))
        x = [1.0, 0.0, 0.0]
        y = norm(cross(n, x))
        out += [f'    <shape type="rectangle" id="plate{i}">',
                '        <transform name="to_world">',
                f'            <matrix value="{matrix([scale(x, 4.0), scale(y, 0.6), n], centre)}"/>',
                '        </transform>',
                '        <bsdf type="phong">',
                '            <rgb name="diffuse_reflectance" value="0.05"/>',
                '            <rgb name="specular_reflectance" value="0.9"/>',
                f'            <float name="exponent" value="{exponent:g}"/>',
                '        </bsdf>',
                '    </shape>']
    for i, (x, radius, radiance) in enumerate(lights):
        out += [f'    <shape type="sphere" id="light{i}">',
                f'        <point name="center" x="{x}" y="{light_y}" z="{light_z}"/>',
                f'        <float name="radius" value="{radius}"/>',
                f'        <emitter type="area"><rgb name="radiance" value="{radiance}"/></emitter>',
                '    </shape>']
    out += ['    <!-- a small fill light above the camera, and a floor for it to light -->',
            '    <shape type="sphere" id="fill">',
            '        <point name="center" x="0" y="10" z="10"/>',
            '        <float name="radius" value="0.5"/>',
            '        <emitter type="area"><rgb name="radiance" value="8"/></emitter>',
            '    </shape>',
            '    <shape type="rectangle" id="floor">',
            '        <transform name="to_world">',
            f'            <matrix value="{matrix([[10, 0, 0], [0, 0, -10], [0, 1, 0]], [0, -4.2, 0])}"/>',
            '        </transform>',
            '        <bsdf type="diffuse"><rgb name="reflectance" value="0.3"/></bsdf>',
            '    </shape>',
            '</scene>']
    return "\n".join(out) + "\n"


def many_lights():
    out = ['<scene version="3.0.0">',
           '    <default name="spp" value="16"/>',
           '    <default name="res" value="256"/>',
           '    <integrator type="direct">',
           '        <string name="strategy" value="light-solid-angle"/>',
           '    </integrator>',
           '    <sensor type="perspective">',
           '        <float name="fov" value="50"/>',
           '        <transform name="to_world">',
           '            <lookat origin="0,9,9" target="0,0,0" up="0,1,0"/>',
           '        </transform>',
           '        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>',
           '        <film type="hdrfilm">',
           '            <integer name="width" value="$res"/>',
           '            <integer name="height" value="$res"/>',
           '            <rfilter type="box"/>',
           '        </film>',
           '    </sensor>',
           '    <shape type="rectangle" id="floor">',
           '        <transform name="to_world">',
           f'            <matrix value="{matrix([[6, 0, 0], [0, 0, -6], [0, 1, 0]], [0, 0, 0])}"/>',
           '        </transform>',
           '        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>',
           '    </shape>',
           '    <!-- one large rectangle light facing down, as powerful as the 100 small ones together -->',
           '    <shape type="rectangle" id="large-light">',
           '        <transform name="to_world">',
           f'            <matrix value="{matrix([[1.5, 0, 0], [0, 0, 1.5], [0, -1, 0]], [-3, 4, -3])}"/>',
           '        </transform>',
           '        <emitter type="area"><rgb name="radiance" value="20"/></emitter>',
           '    </shape>']
    for i in range(10):
        for j in range(10):
            x, z = -4.5 + i, -4.5 + j
            hue = [(i + 1) / 10, 0.5, (j + 1) / 10]
            out += [f'    <shape type="sphere" id="small-{i}-{j}">',
                    f'        <point name="center" x="{x}" y="0.6" z="{z}"/>',
                    '        <float name="radius" value="0.05"/>',
                    f'        <emitter type="area"><rgb name="radiance" value="{60 * hue[0]:.3g}, {60 * hue[1]:.3g}, {60 * hue[2]:.3g}"/></emitter>',
                    '    </shape>']
    out.append('</scene>')
    return "\n".join(out) + "\n"


def sky_image(width=128, height=64):
    """A blue sky brightening to a white horizon, a dim brown ground, and a
    2 × 2-texel sun of 3000× the sky's radiance about 25° above the horizon
    (rows from the top, +y; Mitsuba's u = atan2(x, -z) / 2π)."""
    rows = []
    for y in range(height):
        theta = math.pi * (y + 0.5) / height
        row = []
        for x in range(width):
            if theta < math.pi / 2:
                t = math.cos(theta)
                c = [0.9 - 0.6 * t, 1.0 - 0.4 * t, 1.2]
            else:
                c = [0.12, 0.09, 0.06]
            if x in (40, 41) and y in (18, 19):
                c = [3000.0, 2700.0, 2300.0]
            row.append(c)
        rows.append(row)
    return rows


def write_pfm(path, rows):
    """A little-endian colour PFM; PFM stores the bottom row first."""
    import struct
    height, width = len(rows), len(rows[0])
    with open(path, "wb") as f:
        f.write(f"PF\n{width} {height}\n-1.0\n".encode())
        for row in reversed(rows):
            f.write(struct.pack("<" + "f" * 3 * width, *[v for c in row for v in c]))


def sky(glossy=False):
    """The sky scene; `glossy`: the balls in mcrender's Blinn-Phong (`phong`,
    not a Mitsuba plugin) of exponents 40 and 400, for the product strategies."""
    if glossy:
        left = ('<bsdf type="phong"><rgb name="diffuse_reflectance" value="0.25, 0.08, 0.05"/>'
                '<rgb name="specular_reflectance" value="0.6"/><float name="exponent" value="40"/></bsdf>')
        right = ('<bsdf type="phong"><rgb name="diffuse_reflectance" value="0.05, 0.1, 0.2"/>'
                 '<rgb name="specular_reflectance" value="0.7"/><float name="exponent" value="400"/></bsdf>')
    else:
        left = '<bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.3, 0.2"/></bsdf>'
        right = '<bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.6, 0.8"/></bsdf>'
    out = ['<scene version="3.0.0">',
           '    <default name="spp" value="64"/>',
           '    <default name="res" value="128"/>',
           '    <integrator type="direct"/>',
           '    <sensor type="perspective">',
           '        <float name="fov" value="40"/>',
           '        <transform name="to_world">',
           '            <lookat origin="0,2.5,6" target="0,0.6,0" up="0,1,0"/>',
           '        </transform>',
           '        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>',
           '        <film type="hdrfilm">',
           '            <integer name="width" value="$res"/>',
           '            <integer name="height" value="$res"/>',
           '            <rfilter type="box"/>',
           '        </film>',
           '    </sensor>',
           '    <emitter type="envmap">',
           '        <string name="filename" value="sky.pfm"/>',
           '        <float name="scale" value="0.5"/>',
           '        <transform name="to_world"><rotate y="1" angle="30"/></transform>',
           '    </emitter>',
           '    <shape type="rectangle" id="floor">',
           '        <transform name="to_world">',
           '            <matrix value="4 0 0 0 0 0 1 0 0 -4 0 0 0 0 0 1"/>',
           '        </transform>',
           '        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>',
           '    </shape>',
           '    <shape type="sphere" id="left">',
           '        <point name="center" x="-0.9" y="0.7" z="0"/>',
           '        <float name="radius" value="0.7"/>',
           f'        {left}',
           '    </shape>',
           '    <shape type="sphere" id="right">',
           '        <point name="center" x="0.9" y="0.5" z="0.6"/>',
           '        <float name="radius" value="0.5"/>',
           f'        {right}',
           '    </shape>',
           '</scene>']
    return "\n".join(out) + "\n"




LANTERN_MESHES = [("warm", "1.5, 1.1, 0.6"), ("amber", "5, 2.5, 0.5"), ("blue", "0.4, 0.8, 4"), ("white", "11, 11, 11")]


def lantern_meshes(count=10_000, seed=7):
    """`count` triangles spread over the meshes of LANTERN_MESHES: centres
    uniform over x, z in [-20, 20] at heights 0.3-2, edges 0.03-0.15 long,
    normals uniform on the sphere (half of them face the floor). Returns
    {name: binary little-endian PLY bytes}."""
    rng = random.Random(seed)
    triangles = {name: [] for name, _ in LANTERN_MESHES}
    for k in range(count):
        name = LANTERN_MESHES[k % len(LANTERN_MESHES)][0]
        c = [rng.uniform(-20, 20), rng.uniform(0.3, 2.0), rng.uniform(-20, 20)]
        z = rng.uniform(-1, 1)
        phi = rng.uniform(0, 2 * math.pi)
        r = math.sqrt(1 - z * z)
        n = [r * math.cos(phi), z, r * math.sin(phi)]
        helper = [1, 0, 0] if abs(n[0]) < 0.9 else [0, 1, 0]
        t = norm(cross(n, helper))
        b = cross(n, t)
        size = rng.uniform(0.03, 0.15)
        corners = []
        for i in range(3):
            a = 2 * math.pi * i / 3
            corners.append(add(c, add(scale(t, size * math.cos(a)), scale(b, size * math.sin(a)))))
        # Counter-clockwise about n: the front face (Mitsuba's) faces n.
        triangles[name].append(corners)
    files = {}
    for name, tris in triangles.items():
        header = ("ply\nformat binary_little_endian 1.0\n"
                  f"element vertex {3 * len(tris)}\nproperty float x\nproperty float y\nproperty float z\n"
                  f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n")
        body = bytearray(header.encode())
        for tri in tris:
            for v in tri:
                body += struct.pack("<3f", *v)
        for i in range(len(tris)):
            body += struct.pack("<B3i", 3, 3 * i, 3 * i + 1, 3 * i + 2)
        files[name] = bytes(body)
    return files


def lanterns():
    out = ['<scene version="3.0.0">',
           '    <default name="spp" value="16"/>',
           '    <default name="res" value="192"/>',
           '    <!-- -D hide=true: the floor alone, what light picking changes -->',
           '    <default name="hide" value="false"/>',
           '    <integrator type="direct"><boolean name="hide_emitters" value="$hide"/></integrator>',
           '    <sensor type="perspective">',
           '        <float name="fov" value="45"/>',
           '        <transform name="to_world">',
           '            <lookat origin="0,14,24" target="0,0,-3" up="0,1,0"/>',
           '        </transform>',
           '        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>',
           '        <film type="hdrfilm">',
           '            <integer name="width" value="$res"/>',
           '            <integer name="height" value="$res"/>',
           '            <rfilter type="box"/>',
           '        </film>',
           '    </sensor>',
           '    <shape type="rectangle" id="floor">',
           '        <transform name="to_world">',
           '            <matrix value="21 0 0 0 0 0 1 0 0 -21 0 0 0 0 0 1"/>',
           '        </transform>',
           '        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>',
           '    </shape>']
    for name, radiance in LANTERN_MESHES:
        out += [f'    <shape type="ply" id="{name}">',
                f'        <string name="filename" value="{name}.ply"/>',
                f'        <emitter type="area"><rgb name="radiance" value="{radiance}"/></emitter>',
                '    </shape>']
    out.append('</scene>')
    return "\n".join(out) + "\n"


for name, data in lantern_meshes().items():
    path = os.path.join(HERE, "lanterns", f"{name}.ply")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
    print("wrote", path)

for name, text in [("veach-mis/scene.xml", veach()), ("many-lights/scene.xml", many_lights()),
                   ("sky/scene.xml", sky()), ("sky/glossy.xml", sky(glossy=True)),
                   ("lanterns/scene.xml", lanterns())]:
    path = os.path.join(HERE, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    print("wrote", path)
write_pfm(os.path.join(HERE, "sky", "sky.pfm"), sky_image())
print("wrote", os.path.join(HERE, "sky", "sky.pfm"))
