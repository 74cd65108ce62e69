<!-- Numerical hazards (docs/robustness.md): zero-area and needle triangles,
     grazing rays, lights touching and lying in surfaces, scales from 10^-4
     to 10^5. Every sample must be finite; validation drops the two zero-area
     triangles. -->
<scene version="3.0.0">
    <default name="res" value="24"/>
    <default name="spp" value="4"/>
    <sensor type="perspective">
        <float name="fov" value="60"/>
        <!-- 10^-3 above a 10^5-wide floor: its far part is seen at grazing angles. -->
        <transform name="to_world">
            <lookat origin="0, 0.001, 4" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <bsdf type="phong" id="sharp">
        <rgb name="diffuse_reflectance" value="0.1"/>
        <rgb name="specular_reflectance" value="0.8"/>
        <float name="exponent" value="100000"/>
    </bsdf>
    <bsdf type="phong" id="flat">
        <rgb name="diffuse_reflectance" value="0.4"/>
        <rgb name="specular_reflectance" value="0.6"/>
        <float name="exponent" value="0"/>
    </bsdf>
    <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="1"/></bsdf></bsdf>

    <!-- The floor, 200 wide, and a ceiling 2·10^5 wide (wider floors lose
         grazing hits near the camera to the triangle test's conservative
         error bound: see docs/robustness.md). -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="100"/><rotate x="1" angle="-90"/></transform>
        <ref id="sharp"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="1e5"/><rotate x="1" angle="90"/><translate y="20"/></transform>
        <ref id="white"/>
    </shape>
    <!-- A lamp lying in the floor's plane, and one 10^-6 above it. -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="-90"/><translate x="-1"/></transform>
        <emitter type="area"><rgb name="radiance" value="5"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="-90"/><translate x="0.5" y="1e-6" z="1"/></transform>
        <emitter type="area"><rgb name="radiance" value="3"/></emitter>
    </shape>
    <!-- A spherical lamp resting on the floor, and a 10^-4 one inside the needles' plane. -->
    <shape type="sphere">
        <point name="center" x="1.2" y="0.4" z="0"/>
        <float name="radius" value="0.4"/>
        <ref id="flat"/>
        <emitter type="area"><rgb name="radiance" value="2"/></emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="0" y="0.5" z="0"/>
        <float name="radius" value="1e-4"/>
        <emitter type="area"><rgb name="radiance" value="1000"/></emitter>
    </shape>
    <!-- A wall of radius 10^4 touching the floor. -->
    <shape type="sphere">
        <point name="center" x="0" y="0" z="-10003"/>
        <float name="radius" value="1e4"/>
        <ref id="white"/>
    </shape>
    <!-- Degenerate and needle triangles, and a cube 10^-4 wide. -->
    <shape type="obj">
        <string name="filename" value="needles.obj"/>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="1e-4"/><translate x="-0.5" y="0.6" z="1"/></transform>
        <ref id="flat"/>
    </shape>
    <!-- A point light on the floor and one on the big sphere's surface. -->
    <emitter type="point">
        <point name="position" x="-0.3" y="0" z="0.5"/>
        <rgb name="intensity" value="1"/>
    </emitter>
    <emitter type="point">
        <point name="position" x="0.5" y="1" z="-3"/>
        <rgb name="intensity" value="10"/>
    </emitter>
</scene>
