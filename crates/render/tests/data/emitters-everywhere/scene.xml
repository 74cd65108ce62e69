<!-- A room whose walls mostly emit (written for mcrender's tests): four emitting
     walls (one-sided, facing in) and a diffuse floor, so that most primitives are
     emitters and emitter-only rays use the closest hit of the whole scene
     (World::emitter_hit). -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="70"/>
        <transform name="to_world">
            <lookat origin="0, 0.5, 0.9" target="0, -0.2, -1" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="32"/>
            <integer name="height" value="32"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <!-- Floor (y = -1, facing up), diffuse. -->
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/><translate y="-1"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <!-- Back wall (z = -1, facing +z). -->
    <shape type="rectangle">
        <transform name="to_world"><translate z="-1"/></transform>
        <emitter type="area"><rgb name="radiance" value="1, 0.8, 0.6"/></emitter>
    </shape>
    <!-- Left and right walls (x = ∓1, facing in). -->
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="90"/><translate x="-1"/></transform>
        <emitter type="area"><rgb name="radiance" value="0.5, 1, 0.5"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="-90"/><translate x="1"/></transform>
        <emitter type="area"><rgb name="radiance" value="0.4, 0.4, 1"/></emitter>
    </shape>
    <!-- Ceiling (y = 1, facing down). -->
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="90"/><translate y="1"/></transform>
        <emitter type="area"><rgb name="radiance" value="2"/></emitter>
    </shape>
</scene>
