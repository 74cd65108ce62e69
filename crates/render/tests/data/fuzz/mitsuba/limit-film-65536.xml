<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm"><integer name="width" value="65536"/><integer name="height" value="65536"/></film></sensor></scene>
