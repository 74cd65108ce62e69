//! The Mitsuba loader's BSDF and texture rows: every BSDF of the table with
//! Mitsuba's parameter names and defaults builds the model it names (checked
//! field by field), textures nest inline or by reference, a file read by
//! two textures is read once (its texels shared), and the mistakes Mitsuba
//! refuses are refused with one message naming the element.

use std::path::Path;
use std::sync::Arc;

use render::bsdf::microfacet::Distribution;
use render::bsdf::{Bsdf, Material, Sides, ior};
use render::image_io::{Image, WriteOptions, write_image};
use render::scene::{LoadError, Rgb};
use render::scene::{mitsuba, validate};
use render::texture::{FilterType, Texture, WrapMode};
use sampling::{Vec2, Vec3};

/// The scene of one shape with the `<bsdf>` `bsdf` (and `extra` elements
/// before it), under a light: what the loader makes of it, validated.
fn load(extra: &str, bsdf: &str, dir: &Path) -> Result<Material, LoadError> {
    let xml = format!(
        r#"<scene version="3.0.0">
            {extra}
            <shape type="sphere">{bsdf}</shape>
            <shape type="rectangle"><emitter type="area"/></shape>
        </scene>"#
    );
    let mut scene = mitsuba::load_str(&xml, dir, "m.xml", &[])?;
    validate::validate_and_clean(&mut scene)?;
    Ok(scene.materials[scene.shapes[0].material].material.clone())
}

fn material(bsdf: &str) -> Material {
    load("", bsdf, Path::new("")).unwrap_or_else(|e| panic!("{bsdf}: {e}"))
}

fn error(bsdf: &str) -> String {
    match load("", bsdf, Path::new("")) {
        Ok(m) => panic!("{bsdf} loaded as {m}"),
        Err(e) => e.to_string(),
    }
}

fn constant<T: render::texture::Texel>(t: &Texture<T>) -> T {
    t.constant().expect("a constant")
}

#[test]
fn conductors_take_presets_or_indices_and_roughness() {
    let m = material(r#"<bsdf type="conductor"/>"#);
    let Bsdf::Conductor(c) = m.front() else {
        panic!("{m}")
    };
    // Mitsuba 3's default "none": a perfect mirror.
    assert_eq!((constant(&c.eta), constant(&c.k)), (Vec3::ZERO, Vec3::ONE));
    let m = material(r#"<bsdf type="conductor"><string name="material" value="Au"/></bsdf>"#);
    let Bsdf::Conductor(c) = m.front() else {
        panic!("{m}")
    };
    assert_eq!(
        (constant(&c.eta), constant(&c.k)),
        ior::conductor("Au").unwrap()
    );
    let m = material(
        r#"<bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha_u" value="0.4"/><float name="alpha_v" value="0.4"/>
            <rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.1"/>
            <rgb name="specular_reflectance" value="0.9"/>
        </bsdf>"#,
    );
    let Bsdf::RoughConductor(c) = m.front() else {
        panic!("{m}")
    };
    assert_eq!(c.roughness.distribution, Distribution::Ggx);
    assert_eq!(
        (
            constant(&c.roughness.alpha_u),
            constant(&c.roughness.alpha_v)
        ),
        (0.4, 0.4)
    );
    assert_eq!(constant(&c.k), Vec3::new(3.9, 2.4, 2.1));
    assert_eq!(constant(&c.specular_reflectance), Vec3::splat(0.9));
    assert!(c.roughness.sample_visible);
    let m = material(r#"<bsdf type="roughconductor"/>"#);
    let Bsdf::RoughConductor(c) = m.front() else {
        panic!("{m}")
    };
    // Mitsuba's defaults: Beckmann, α = 0.1.
    assert_eq!(c.roughness.distribution, Distribution::Beckmann);
    assert_eq!(constant(&c.roughness.alpha_u), 0.1);
    assert!(!m.is_two_sided());
}

#[test]
fn dielectrics_take_indices_by_number_or_name() {
    let m = material(r#"<bsdf type="dielectric"/>"#);
    let Bsdf::Dielectric(d) = m.front() else {
        panic!("{m}")
    };
    // bk7 / air.
    assert!((d.eta - 1.5046 / 1.000_277).abs() < 1e-6);
    assert_eq!(m.sides(), &Sides::Own);
    let m = material(
        r#"<bsdf type="dielectric"><string name="int_ior" value="water"/>
            <float name="ext_ior" value="1.0"/></bsdf>"#,
    );
    let Bsdf::Dielectric(d) = m.front() else {
        panic!("{m}")
    };
    assert_eq!(d.eta, 1.333);
    let m = material(
        r#"<bsdf type="thindielectric"><float name="int_ior" value="1.4"/>
            <rgb name="specular_transmittance" value="0.5"/></bsdf>"#,
    );
    let Bsdf::ThinDielectric(d) = m.front() else {
        panic!("{m}")
    };
    assert!((d.eta - 1.4 / 1.000_277).abs() < 1e-6);
    assert_eq!(constant(&d.specular_transmittance), Vec3::splat(0.5));
    let m = material(
        r#"<bsdf type="roughdielectric"><float name="alpha" value="0.3"/>
            <string name="distribution" value="ggx"/></bsdf>"#,
    );
    let Bsdf::RoughDielectric(d) = m.front() else {
        panic!("{m}")
    };
    assert_eq!(constant(&d.roughness.alpha_v), 0.3);
}

#[test]
fn plastics_and_twosided() {
    let m = material(
        r#"<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.9, 0.3, 0.4"/>
            <float name="int_ior" value="1.9"/><boolean name="nonlinear" value="true"/></bsdf>"#,
    );
    let Bsdf::Plastic(p) = m.front() else {
        panic!("{m}")
    };
    assert!((p.eta - 1.9 / 1.000_277).abs() < 1e-6 && p.nonlinear);
    let m = material(r#"<bsdf type="roughplastic"><float name="alpha" value="0.2"/></bsdf>"#);
    let Bsdf::RoughPlastic(p) = m.front() else {
        panic!("{m}")
    };
    // polypropylene / air.
    assert!((p.eta - 1.49 / 1.000_277).abs() < 1e-6);
    assert_eq!(constant(&p.diffuse_reflectance), Vec3::splat(0.5));
    let two = material(
        r#"<bsdf type="twosided"><bsdf type="diffuse"/>
            <bsdf type="roughconductor"/></bsdf>"#,
    );
    assert!(matches!(two.front(), Bsdf::Diffuse(_)));
    assert!(matches!(two.sides(), Sides::Back(Bsdf::RoughConductor(_))));
    let one = material(r#"<bsdf type="twosided"><bsdf type="plastic"/></bsdf>"#);
    assert_eq!(one.sides(), &Sides::Both);
}

/// A 2 × 2 PNG: sRGB codes (0, 64, 128, 255) on a grey ramp.
fn write_png(dir: &Path) {
    let image = Image::from_fn(2, 2, |x, y| {
        let code = [0.0f32, 64.0, 128.0, 255.0][(y * 2 + x) as usize] / 255.0;
        Vec3::splat(render::image_io::srgb_to_linear(code))
    });
    write_image(&dir.join("ramp.png"), &image, &WriteOptions::default()).unwrap();
}

#[test]
fn textures_nest_inline_or_by_reference_and_share_their_texels() {
    let dir = std::env::temp_dir().join(format!("mcrender-bsdfs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_png(&dir);
    let bitmap = |name: &str, extra: &str| {
        format!(
            r#"<texture type="bitmap" name="{name}"><string name="filename" value="ramp.png"/>{extra}</texture>"#
        )
    };
    let m = load(
        "",
        &format!(
            r#"<bsdf type="diffuse">{}</bsdf>"#,
            bitmap("reflectance", "")
        ),
        &dir,
    )
    .unwrap();
    let Bsdf::Diffuse(d) = m.front() else {
        panic!("{m}")
    };
    let Texture::Bitmap(b) = &d.reflectance else {
        panic!("{m}")
    };
    assert_eq!((b.filter, b.wrap), (FilterType::Bilinear, WrapMode::Repeat));
    // Texel (1, 0) holds code 64: Mitsuba's 0.0512694 (its sRGB fit).
    let texel = d.reflectance.eval(Vec2::new(0.75, 0.25));
    assert!(
        (texel - Rgb::splat(0.051_269_4)).abs().max_element() < 2e-5,
        "{texel}"
    );
    // raw: the code's value; nearest; clamp; to_uv; a roughness texture.
    let extra = r#"<boolean name="raw" value="true"/><string name="filter_type" value="nearest"/>
        <string name="wrap_mode" value="clamp"/>
        <transform name="to_uv"><scale x="0.5" y="0.5"/></transform>"#;
    let m = load(
        "",
        &format!(
            r#"<bsdf type="roughconductor">{}</bsdf>"#,
            bitmap("alpha", extra)
        ),
        &dir,
    )
    .unwrap();
    let Bsdf::RoughConductor(c) = m.front() else {
        panic!("{m}")
    };
    // uv (1, 1) maps to (0.5, 0.5): texel (1, 1), code 255.
    assert_eq!(c.roughness.alpha_u.eval(Vec2::new(1.0, 1.0)), 1.0);
    assert_eq!(c.roughness.alpha_u.eval(Vec2::new(1.5, 0.1)), 64.0 / 255.0);
    // Clamped beyond the edge: uv (4, −3) maps to (2, −1.5), texel (1, 0).
    assert_eq!(c.roughness.alpha_u.eval(Vec2::new(4.0, -3.0)), 64.0 / 255.0);
    // By reference, twice: one read, shared texels.
    let top = r#"<texture type="bitmap" id="ramp"><string name="filename" value="ramp.png"/></texture>
        <texture type="checkerboard" id="board"><rgb name="color0" value="0.8"/>
            <transform name="to_uv"><scale x="4" y="4"/></transform></texture>"#;
    let xml = format!(
        r#"<scene version="3.0.0">{top}
            <shape type="sphere"><bsdf type="diffuse"><ref name="reflectance" id="ramp"/></bsdf></shape>
            <shape type="sphere"><bsdf type="plastic"><ref name="diffuse_reflectance" id="ramp"/></bsdf></shape>
            <shape type="sphere"><bsdf type="roughplastic"><ref name="diffuse_reflectance" id="board"/></bsdf></shape>
            <shape type="rectangle"><emitter type="area"/></shape>
        </scene>"#
    );
    let scene = mitsuba::load_str(&xml, &dir, "m.xml", &[]).unwrap();
    let texture = |i: usize| match scene.materials[scene.shapes[i].material].material.front() {
        Bsdf::Diffuse(d) => d.reflectance.clone(),
        Bsdf::Plastic(p) => p.diffuse_reflectance.clone(),
        Bsdf::RoughPlastic(p) => p.diffuse_reflectance.clone(),
        other => panic!("{other}"),
    };
    match (texture(0), texture(1)) {
        (Texture::Bitmap(a), Texture::Bitmap(b)) => {
            assert!(std::ptr::eq(a.texels(), b.texels()), "one read of ramp.png");
            assert!(Arc::strong_count(&a) >= 2);
        }
        other => panic!("{other:?}"),
    }
    let board = texture(2);
    assert_eq!(board.eval(Vec2::new(0.1, 0.1)), Rgb::splat(0.8));
    assert_eq!(board.eval(Vec2::new(0.2, 0.1)), Rgb::splat(0.2));
    let missing = load(
        "",
        r#"<bsdf type="diffuse"><ref name="reflectance" id="nothing"/></bsdf>"#,
        &dir,
    )
    .unwrap_err()
    .to_string();
    assert!(
        missing.contains("no object with id \"nothing\" is declared"),
        "{missing}"
    );
    let unreadable = load(
        "",
        &format!(
            r#"<bsdf type="diffuse">{}</bsdf>"#,
            bitmap("reflectance", "").replace("ramp", "absent")
        ),
        &dir,
    )
    .unwrap_err()
    .to_string();
    assert!(
        unreadable.contains("absent.png") && unreadable.contains("m.xml:"),
        "{unreadable}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Mistakes Mitsuba refuses, each with one message naming the line.
#[test]
fn mistakes_are_refused_with_their_line() {
    for (bsdf, expected) in [
        (
            r#"<bsdf type="conductor"><string name="material" value="Au"/><rgb name="eta" value="1"/></bsdf>"#,
            "either \"material\"",
        ),
        (
            r#"<bsdf type="conductor"><string name="material" value="Unobtainium"/></bsdf>"#,
            "no conductor preset",
        ),
        (
            r#"<bsdf type="roughconductor"><float name="alpha_u" value="0.1"/></bsdf>"#,
            "both \"alpha_u\" and \"alpha_v\"",
        ),
        (
            r#"<bsdf type="roughconductor"><float name="alpha" value="0.1"/><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.1"/></bsdf>"#,
            "not both",
        ),
        (
            r#"<bsdf type="roughconductor"><string name="distribution" value="phong"/></bsdf>"#,
            "not one of beckmann, ggx",
        ),
        (
            r#"<bsdf type="dielectric"><string name="int_ior" value="glass"/></bsdf>"#,
            "no index of refraction is called \"glass\"",
        ),
        (
            r#"<bsdf type="roughdielectric"><float name="int_ior" value="1"/><float name="ext_ior" value="1"/></bsdf>"#,
            "must differ",
        ),
        (
            r#"<bsdf type="roughdielectric"><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf>"#,
            "anisotropic roughness",
        ),
        (
            r#"<bsdf type="roughplastic"><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf>"#,
            "isotropic",
        ),
        (
            r#"<bsdf type="twosided"><bsdf type="dielectric"/></bsdf>"#,
            "transmits",
        ),
        (
            r#"<bsdf type="twosided"><bsdf type="diffuse"/><bsdf type="diffuse"/><bsdf type="diffuse"/></bsdf>"#,
            "a third",
        ),
        (r#"<bsdf type="twosided"/>"#, "one or two nested"),
        (
            r#"<bsdf type="diffuse"><texture type="bitmap" name="reflectance"><string name="filter_type" value="ewa"/><string name="filename" value="x.png"/></texture></bsdf>"#,
            "not one of bilinear, nearest",
        ),
        (
            r#"<bsdf type="diffuse"><texture type="noise" name="reflectance"/></bsdf>"#,
            "supported: bitmap, checkerboard",
        ),
        (
            r#"<bsdf type="conductor"><float name="alpha" value="0.2"/></bsdf>"#,
            "takes no parameter \"alpha\"",
        ),
        (
            r#"<bsdf type="plastic"><float name="diffuse_reflectance" value="1.5"/></bsdf>"#,
            "diffuse_reflectance",
        ),
    ] {
        let message = error(bsdf);
        assert!(
            message.contains(expected) && message.contains("m.xml:"),
            "{bsdf}: {message}"
        );
        assert_eq!(message.lines().count(), 1, "{message}");
    }
}

/// A shape without a `<bsdf>` is diffuse 0.5, and black if it emits, as
/// Mitsuba's `Shape` makes its default (checked against Mitsuba 3.9.1; the
/// comparison renders of `tests/mitsuba_renders.rs` rely on it).
#[test]
fn shapes_without_a_bsdf_are_grey_and_emitters_black() {
    let xml = r#"<scene version="3.0.0">
        <shape type="sphere"/>
        <shape type="rectangle"><emitter type="area"/></shape>
        <shape type="disk"/>
        <shape type="disk"><emitter type="area"/></shape>
    </scene>"#;
    let scene = mitsuba::load_str(xml, Path::new(""), "m.xml", &[]).unwrap();
    let reflectance = |i: usize| match scene.materials[scene.shapes[i].material].material.front() {
        Bsdf::Diffuse(d) => constant(&d.reflectance),
        other => panic!("{other}"),
    };
    assert_eq!(
        [
            reflectance(0),
            reflectance(1),
            reflectance(2),
            reflectance(3)
        ],
        [Vec3::splat(0.5), Vec3::ZERO, Vec3::splat(0.5), Vec3::ZERO]
    );
    assert_eq!(scene.shapes[0].material, scene.shapes[2].material);
    assert_eq!(scene.materials.len(), 2, "one default of each kind");
}
