<scene version="3.0.0" xmlns:x="urn:x">
<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
<x:shape type="sphere"/>
</scene>
