//! The upgrade of scene files of Mitsuba 0.4–0.6 (versions before 2.0) as
//! Mitsuba 3 performs it (`upgrade_from_v1` of its parser), applied to each
//! element of such a file as it is read: camelCase parameter names become
//! snake_case (`toWorld` → `to_world`, `maxDepth` → `max_depth`), a diffuse
//! BSDF's `diffuse_reflectance` becomes `reflectance`, and the texture
//! coordinates' `uoffset`, `voffset`, `uscale`, `vscale` become a `to_uv`
//! transform (scale · translate). Beyond Mitsuba 3.9, which refuses them,
//! `<lookAt>` is read as `<lookat>` (as Mitsuba 3.0–3.6 did); `ldrfilm` is
//! read by the film builder.

use super::{Element, Position};

/// Upgrades `element` (of an old file), whose children are upgraded already.
pub(super) fn element(element: &mut Element) {
    if element.tag == "lookAt" {
        element.tag = "lookat".into();
    }
    if element.tag != "default"
        && let Some((_, name)) = element.attributes.iter_mut().find(|(k, _)| k == "name")
    {
        *name = camel_to_snake(name);
    }
    if element.tag == "bsdf" && element.get("type") == Some("diffuse") {
        for child in &mut element.children {
            if let Some((_, name)) = child.attributes.iter_mut().find(|(k, _)| k == "name")
                && name == "diffuse_reflectance"
            {
                *name = "reflectance".into();
            }
        }
    }
    uv_transform(element);
}

/// Mitsuba's `camel_to_underscore_case`: where a lowercase letter is
/// followed by an uppercase one, `_` and the uppercase run in lowercase.
pub(super) fn camel_to_snake(name: &str) -> String {
    let chars: Vec<char> = name.chars().collect();
    let mut out = String::with_capacity(name.len() + 4);
    let mut i = 0;
    while i < chars.len() {
        if i > 0 && chars[i - 1].is_ascii_lowercase() && chars[i].is_ascii_uppercase() {
            out.push('_');
            while i < chars.len() && chars[i].is_ascii_uppercase() {
                out.push(chars[i].to_ascii_lowercase());
                i += 1;
            }
        } else {
            out.push(chars[i]);
            i += 1;
        }
    }
    out
}

/// `uoffset`/`voffset`/`uscale`/`vscale` floats replaced by
/// `<transform name="to_uv">` of translate(offset) then scale(scale).
fn uv_transform(element: &mut Element) {
    const KEYS: [&str; 4] = ["uoffset", "voffset", "uscale", "vscale"];
    let is_uv = |e: &Element| e.tag == "float" && e.get("name").is_some_and(|n| KEYS.contains(&n));
    if !element.children.iter().any(is_uv) {
        return;
    }
    let mut values: [Option<String>; 4] = Default::default();
    let mut at: Option<Position> = None;
    element.children.retain(|child| {
        if !is_uv(child) {
            return true;
        }
        let key = KEYS.iter().position(|k| Some(*k) == child.get("name"));
        if let Some(k) = key {
            values[k] = child.get("value").map(str::to_owned);
        }
        at.get_or_insert_with(|| child.at.clone());
        false
    });
    let Some(at) = at else { return };
    let op = |tag: &str, x: &Option<String>, y: &Option<String>, default: &str| Element {
        tag: tag.into(),
        attributes: vec![
            ("x".into(), x.clone().unwrap_or_else(|| default.into())),
            ("y".into(), y.clone().unwrap_or_else(|| default.into())),
        ],
        children: Vec::new(),
        at: at.clone(),
    };
    let [uoffset, voffset, uscale, vscale] = &values;
    element.children.push(Element {
        tag: "transform".into(),
        attributes: vec![("name".into(), "to_uv".into())],
        children: vec![
            op("translate", uoffset, voffset, "0"),
            op("scale", uscale, vscale, "1"),
        ],
        at: at.clone(),
    });
}

#[cfg(test)]
mod tests {
    use super::camel_to_snake;

    /// Mitsuba 3.9.1's own results (/work/notes/mitsuba-conventions.md §1.3).
    #[test]
    fn names_as_mitsuba_upgrades_them() {
        for (old, new) in [
            ("toWorld", "to_world"),
            ("intIOR", "int_ior"),
            ("alphaU", "alpha_u"),
            ("fooBarBAZQux", "foo_bar_bazqux"),
            ("XYZabc", "XYZabc"),
            ("aBCdEf", "a_bcd_ef"),
            ("sRGBvalue", "s_rgbvalue"),
            ("B", "B"),
            ("maxDepth", "max_depth"),
            ("sampleCount", "sample_count"),
            ("fileFormat", "file_format"),
            ("faceNormals", "face_normals"),
        ] {
            assert_eq!(camel_to_snake(old), new, "{old}");
        }
    }
}
