<scene version="3.0.0">
    <default name="spp" value="16"/>
    <default name="res" value="192"/>
    <!-- -D hide=true: the floor alone, what light picking changes -->
    <default name="hide" value="false"/>
    <integrator type="direct"><boolean name="hide_emitters" value="$hide"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0,14,24" target="0,0,-3" up="0,1,0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="rectangle" id="floor">
        <transform name="to_world">
            <matrix value="21 0 0 0 0 0 1 0 0 -21 0 0 0 0 0 1"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    </shape>
    <shape type="ply" id="warm">
        <string name="filename" value="warm.ply"/>
        <emitter type="area"><rgb name="radiance" value="1.5, 1.1, 0.6"/></emitter>
    </shape>
    <shape type="ply" id="amber">
        <string name="filename" value="amber.ply"/>
        <emitter type="area"><rgb name="radiance" value="5, 2.5, 0.5"/></emitter>
    </shape>
    <shape type="ply" id="blue">
        <string name="filename" value="blue.ply"/>
        <emitter type="area"><rgb name="radiance" value="0.4, 0.8, 4"/></emitter>
    </shape>
    <shape type="ply" id="white">
        <string name="filename" value="white.ply"/>
        <emitter type="area"><rgb name="radiance" value="11, 11, 11"/></emitter>
    </shape>
</scene>
