<scene version="3.0.0">
<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
<bsdf type="twosided" id="a"><bsdf type="twosided"><bsdf type="diffuse"/></bsdf></bsdf>
</scene>
