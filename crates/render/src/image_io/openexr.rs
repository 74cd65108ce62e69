//! OpenEXR: linear float32 RGB written with ZIP compression; read from any
//! compression the `exr` crate decodes, with channels found by name.

use std::io::Cursor;

use exr::meta::MetaData;
use exr::meta::attribute::{AttributeValue, Text};
use exr::prelude::{
    AnyChannel, Encoding, FlatSamples, ReadChannels, ReadLayers, SpecificChannels, Vec2,
    WritableImage, read,
};
use glam::Vec3;

use super::Image;

/// Most samples (pixels × channels over all layers) a file may declare, so that
/// a forged header cannot exhaust memory: 2^28 float32 samples = 1 GiB.
const MAX_SAMPLES: usize = 1 << 28;

/// The file of `image`: channels R, G, B as float32, ZIP-compressed scan
/// lines, and the integer attribute `spp` when given.
pub(super) fn encode(image: &Image, spp: Option<u32>) -> Result<Vec<u8>, String> {
    let size = (image.width() as usize, image.height() as usize);
    let channels = SpecificChannels::rgb(|at: Vec2<usize>| {
        image.get(at.x() as u32, at.y() as u32).to_array().into()
    });
    let mut file =
        exr::image::Image::from_encoded_channels(size, Encoding::SMALL_LOSSLESS, channels);
    if let Some(spp) = spp {
        let spp = i32::try_from(spp).map_err(|_| format!("{spp} spp do not fit the header"))?;
        file.attributes
            .other
            .insert(Text::from("spp"), AttributeValue::I32(spp));
    }
    let mut bytes = Cursor::new(Vec::new());
    file.write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .map_err(|e| e.to_string())?;
    Ok(bytes.into_inner())
}

/// The header attribute `spp` of an EXR file (read up to its header), if it
/// has one (the crate reads an attribute it does not know as the layer's own).
pub(super) fn spp_attribute(file: impl std::io::Read) -> Option<u32> {
    let meta = MetaData::read_from_unbuffered(file, false).ok()?;
    let name = Text::from("spp");
    meta.headers.iter().find_map(|h| {
        match h
            .own_attributes
            .other
            .get(&name)
            .or_else(|| h.shared_attributes.other.get(&name))
        {
            Some(AttributeValue::I32(spp)) => u32::try_from(*spp).ok(),
            _ => None,
        }
    })
}

/// The first layer's R, G, B channels (or its Y channel as grey), in any
/// sample type, converted to f32.
pub(super) fn decode(bytes: &[u8]) -> Result<Image, String> {
    let meta = MetaData::read_from_buffered(bytes, false).map_err(|e| e.to_string())?;
    let samples = meta
        .headers
        .iter()
        .map(|h| h.layer_size.area().saturating_mul(h.channels.list.len()))
        .fold(0, usize::saturating_add);
    if samples > MAX_SAMPLES {
        return Err(format!(
            "it declares {samples} samples, more than the {MAX_SAMPLES} this reader accepts"
        ));
    }
    let file = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| e.to_string())?;
    let layer = &file.layer_data;
    let list = &layer.channel_data.list;
    let find = |name: &str| list.iter().find(|c| c.name.eq(name));
    let rgb: [&AnyChannel<FlatSamples>; 3] = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(r), Some(g), Some(b), _) => [r, g, b],
        (_, _, _, Some(y)) => [y; 3],
        _ => {
            let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
            return Err(format!(
                "no R, G, B (or Y) channels; the file has {}",
                names.join(", ")
            ));
        }
    };
    let (width, height) = (layer.size.width(), layer.size.height());
    let pixels = width * height;
    if let Some(c) = rgb.iter().find(|c| c.sample_data.len() != pixels) {
        return Err(format!("channel {} is subsampled, not supported", c.name));
    }
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(format!("{width}×{height} pixels is too large"));
    };
    let value = |c: &AnyChannel<FlatSamples>, i| c.sample_data.value_by_flat_index(i).to_f32();
    Ok(Image::from_fn(w, h, |x, y| {
        let i = y as usize * width + x as usize;
        Vec3::new(value(rgb[0], i), value(rgb[1], i), value(rgb[2], i))
    }))
}
