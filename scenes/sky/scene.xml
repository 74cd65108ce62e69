<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="128"/>
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0,2.5,6" target="0,0.6,0" up="0,1,0"/>
        </transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="envmap">
        <string name="filename" value="sky.pfm"/>
        <float name="scale" value="0.5"/>
        <transform name="to_world"><rotate y="1" angle="30"/></transform>
    </emitter>
    <shape type="rectangle" id="floor">
        <transform name="to_world">
            <matrix value="4 0 0 0 0 0 1 0 0 -4 0 0 0 0 0 1"/>
        </transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    </shape>
    <shape type="sphere" id="left">
        <point name="center" x="-0.9" y="0.7" z="0"/>
        <float name="radius" value="0.7"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.3, 0.2"/></bsdf>
    </shape>
    <shape type="sphere" id="right">
        <point name="center" x="0.9" y="0.5" z="0.6"/>
        <float name="radius" value="0.5"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.6, 0.8"/></bsdf>
    </shape>
</scene>
