<scene version="0.5.0">
<shape type="rectangle"><transform name="toWorld"><scale value="2"/></transform><emitter type="area"><spectrum name="radiance" value="400:1, 700:2"/></emitter></shape>
</scene>
