//! The plugin table of the Mitsuba loader: every plugin it knows, with the
//! parameters it takes (Mitsuba's names and defaults) and the part of the
//! scene description it builds. One row per plugin, in one table per kind of
//! element; a builder takes its parameters from the [`Plugin`] by name and
//! [`Plugin::finish`] refuses what is left.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};
use sampling::SamplerKind;

use super::xml::{Child, Document, Ids, PROPERTY_TAGS, Plugin, Position, shorten};
use crate::bsdf::microfacet::{Distribution, Roughness};
use crate::bsdf::{
    Bsdf, Conductor, Dielectric, Diffuse, Material, Phong, Plastic, RoughConductor,
    RoughDielectric, RoughPlastic, Sides, ThinDielectric, ior,
};
use crate::image_io::read_image;
use crate::light::{ConstantLight, EnvironmentMap, Light, PointLight};
use crate::scene::Rgb;
use crate::scene::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, IntegratorKind, MaterialDescription, SceneDescription, ShapeDescription,
};
use crate::scene::error::LoadError;
use crate::scene::{obj, ply, transform, validate};
use crate::shape::TriangleMesh;
use crate::texture::{
    Bitmap, Checkerboard, FilterType, Texels, Texture, UvTransform, WrapMode, luminance,
};

/// Mitsuba's default field of view: its 50 mm lens on 36 mm film, 2·atan(36/100).
const DEFAULT_FOV_DEGREES: f32 = 39.597_755;

/// A row of a table: the plugin's `type` and what builds it.
type Row<T> = (&'static str, T);

/// The `type`s of a table, for "supported: …" in messages.
fn names<T>(table: &[Row<T>]) -> String {
    table
        .iter()
        .map(|(name, _)| *name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The builder of `plugin`'s type in `table`, or the error listing the known ones.
fn lookup<T: Copy>(table: &[Row<T>], plugin: &Plugin) -> Result<T, LoadError> {
    table
        .iter()
        .find(|(name, _)| *name == plugin.ty)
        .map(|&(_, build)| build)
        .ok_or_else(|| plugin.unknown_type(&names(table)))
}

/// `<sampler>`s, mapped to ours (docs/samplers.md).
const SAMPLERS: [Row<SamplerKind>; 4] = [
    ("independent", SamplerKind::Independent),
    ("stratified", SamplerKind::Stratified),
    ("multijitter", SamplerKind::Stratified),
    ("ldsampler", SamplerKind::Sobol),
];

/// Builds a reconstruction filter from its parameters.
type FilterBuilder = fn(&mut Plugin) -> Result<FilterDescription, LoadError>;

/// `<rfilter>`s.
const FILTERS: [Row<FilterBuilder>; 2] = [
    ("box", |_| Ok(FilterDescription::Box)),
    ("gaussian", |p| {
        Ok(FilterDescription::Gaussian {
            stddev: p.float("stddev")?.unwrap_or(0.5),
        })
    }),
];

/// Builds the material of a `<bsdf>`.
type BsdfBuilder = fn(&mut Builder, &mut Plugin, &str) -> Result<Material, LoadError>;

/// `<bsdf>`s.
const BSDFS: [Row<BsdfBuilder>; 10] = [
    ("diffuse", |b, p, _| {
        let reflectance = b.rgb_texture(p, "reflectance")?;
        Ok(Material::one_sided(Bsdf::Diffuse(Diffuse::new(
            reflectance.unwrap_or(Texture::Constant(Vec3::splat(0.5))),
        ))))
    }),
    ("phong", |b, p, _| {
        let diffuse = b.rgb_texture(p, "diffuse_reflectance")?;
        let specular = b.rgb_texture(p, "specular_reflectance")?;
        let exponent = p.float("exponent")?.unwrap_or(30.0);
        Ok(Material::one_sided(Bsdf::Phong(Phong::new(
            diffuse.unwrap_or(Texture::Constant(Vec3::splat(0.5))),
            specular.unwrap_or(Texture::Constant(Vec3::splat(0.2))),
            exponent,
        ))))
    }),
    ("twosided", |b, p, name| {
        let mut sides = Vec::new();
        for child in p.children("bsdf") {
            let (material, at) = match child {
                Child::Inline(mut inner) => {
                    let at = inner.at.clone();
                    (b.bsdf(&mut inner, name)?, at)
                }
                Child::Ref(id, at) => {
                    (b.scene.materials[b.resolve(&id, &at)?].material.clone(), at)
                }
            };
            if material.flags().has_transmission() {
                return Err(at.error(format!(
                    "{} transmits: twosided takes reflectors only",
                    material.front().name()
                )));
            }
            sides.push((material.front().clone(), at));
        }
        match <[_; 2]>::try_from(sides) {
            Ok([(front, _), (back, _)]) => Ok(Material::new(front, Sides::Back(back))),
            Err(mut sides) if sides.len() == 1 => Ok(Material::new(sides.remove(0).0, Sides::Both)),
            Err(sides) => match sides.get(2) {
                Some((_, at)) => Err(at.error("a third nested <bsdf> (twosided takes one or two)")),
                None => Err(p.at.error("needs one or two nested <bsdf>s or <ref>s")),
            },
        }
    }),
    ("conductor", |b, p, _| {
        let (eta, k) = b.conductor_index(p)?;
        let specular_reflectance = b.rgb_texture(p, "specular_reflectance")?;
        Ok(Material::one_sided(Bsdf::Conductor(Conductor {
            eta,
            k,
            specular_reflectance: specular_reflectance.unwrap_or(Texture::Constant(Vec3::ONE)),
        })))
    }),
    ("roughconductor", |b, p, _| {
        let (eta, k) = b.conductor_index(p)?;
        let roughness = b.roughness(p)?;
        let specular_reflectance = b.rgb_texture(p, "specular_reflectance")?;
        Ok(Material::one_sided(Bsdf::RoughConductor(RoughConductor {
            roughness,
            eta,
            k,
            specular_reflectance: specular_reflectance.unwrap_or(Texture::Constant(Vec3::ONE)),
        })))
    }),
    ("dielectric", |b, p, _| {
        let eta = relative_ior(p, "bk7")?;
        let (specular_reflectance, specular_transmittance) = b.specular_factors(p)?;
        Ok(Material::one_sided(Bsdf::Dielectric(Dielectric {
            eta,
            specular_reflectance,
            specular_transmittance,
        })))
    }),
    ("thindielectric", |b, p, _| {
        let eta = relative_ior(p, "bk7")?;
        let (specular_reflectance, specular_transmittance) = b.specular_factors(p)?;
        Ok(Material::one_sided(Bsdf::ThinDielectric(ThinDielectric {
            eta,
            specular_reflectance,
            specular_transmittance,
        })))
    }),
    ("roughdielectric", |b, p, _| {
        let eta = relative_ior(p, "bk7")?;
        let roughness = b.roughness(p)?;
        let (specular_reflectance, specular_transmittance) = b.specular_factors(p)?;
        Ok(Material::one_sided(Bsdf::RoughDielectric(
            RoughDielectric {
                roughness,
                eta,
                specular_reflectance,
                specular_transmittance,
            },
        )))
    }),
    ("plastic", |b, p, _| {
        let eta = relative_ior(p, "polypropylene")?;
        let diffuse = b.rgb_texture(p, "diffuse_reflectance")?;
        let specular = b.rgb_texture(p, "specular_reflectance")?;
        let nonlinear = p.boolean("nonlinear")?.unwrap_or(false);
        Ok(Material::one_sided(Bsdf::Plastic(Plastic::new(
            eta,
            diffuse.unwrap_or(Texture::Constant(Vec3::splat(0.5))),
            specular,
            nonlinear,
        ))))
    }),
    ("roughplastic", |b, p, _| {
        let eta = relative_ior(p, "polypropylene")?;
        let diffuse = b.rgb_texture(p, "diffuse_reflectance")?;
        let specular = b.rgb_texture(p, "specular_reflectance")?;
        let nonlinear = p.boolean("nonlinear")?.unwrap_or(false);
        let distribution = distribution(p)?;
        let alpha = match (p.float("alpha")?, p.float("alpha_u")?, p.float("alpha_v")?) {
            (alpha, None, None) => alpha.unwrap_or(0.1),
            (None, Some(u), Some(v)) if u == v => u,
            (None, Some(_), Some(_)) => {
                return Err(p
                    .at
                    .error("roughplastic is isotropic: alpha_u must equal alpha_v"));
            }
            _ => {
                return Err(p
                    .at
                    .error("give either \"alpha\" or both \"alpha_u\" and \"alpha_v\""));
            }
        };
        // Mitsuba's option, always on: the coating's tables sample visible normals.
        let sample_visible = p.boolean("sample_visible")?.unwrap_or(true);
        let mut plastic = RoughPlastic::new(
            distribution,
            alpha,
            eta,
            diffuse.unwrap_or(Texture::Constant(Vec3::splat(0.5))),
            specular,
            nonlinear,
        );
        plastic.roughness.sample_visible = sample_visible;
        Ok(Material::one_sided(Bsdf::RoughPlastic(plastic)))
    }),
];

/// `int_ior / ext_ior`, each a `<float>` or a name of Mitsuba's table
/// (`ext_ior` defaults to air, `int_ior` to `int_default`).
fn relative_ior(p: &mut Plugin, int_default: &str) -> Result<f32, LoadError> {
    let int = ior(p, "int_ior", int_default)?;
    let ext = ior(p, "ext_ior", "air")?;
    if !(int > 0.0 && ext > 0.0) {
        return Err(p.at.error(format!(
            "the indices of refraction must be positive (int_ior {int}, ext_ior {ext})"
        )));
    }
    Ok(int / ext)
}

/// The index of refraction `name`: a `<float>`, or a `<string>` naming one
/// of Mitsuba's ([`ior::dielectric`]); `default` names it when absent.
fn ior(p: &mut Plugin, name: &str, default: &str) -> Result<f32, LoadError> {
    if p.is_string(name) {
        let value = p.string(name)?.unwrap_or_default();
        return ior::dielectric(&value).map_err(|m| p.at.error(format!("\"{name}\": {m}")));
    }
    match p.float(name)? {
        Some(value) => Ok(value),
        None => ior::dielectric(default).map_err(|m| p.at.error(m)),
    }
}

/// A microfacet `distribution` (Mitsuba's default Beckmann).
fn distribution(p: &mut Plugin) -> Result<Distribution, LoadError> {
    let choices = [
        ("beckmann", Distribution::Beckmann),
        ("ggx", Distribution::Ggx),
    ];
    Ok(p.keyword("distribution", &choices)?
        .unwrap_or(Distribution::Beckmann))
}

/// Builds a texture from its parameters (for either colours or numbers).
type TextureBuilder = fn(&mut Builder, &mut Plugin) -> Result<TextureSpec, LoadError>;

/// `<texture>`s.
const TEXTURES: [Row<TextureBuilder>; 2] = [
    ("bitmap", |b, p| {
        let filename = p
            .string("filename")?
            .ok_or_else(|| p.at.error("needs <string name=\"filename\">"))?;
        let raw = p.boolean("raw")?.unwrap_or(false);
        let filters = [
            ("bilinear", FilterType::Bilinear),
            ("nearest", FilterType::Nearest),
        ];
        let filter = p
            .keyword("filter_type", &filters)?
            .unwrap_or(FilterType::Bilinear);
        let wraps = [
            ("repeat", WrapMode::Repeat),
            ("mirror", WrapMode::Mirror),
            ("clamp", WrapMode::Clamp),
        ];
        let wrap = p.keyword("wrap_mode", &wraps)?.unwrap_or(WrapMode::Repeat);
        let to_uv = to_uv(p)?;
        let path = b.base_dir.join(&filename);
        let key = (path.clone(), raw);
        let texels = match b.texels.get(&key) {
            Some(texels) => Arc::clone(texels),
            None => {
                let texels = Arc::new(Texels::load(&path, raw).map_err(|m| p.at.error(m))?);
                b.texels.insert(key, Arc::clone(&texels));
                texels
            }
        };
        Ok(TextureSpec::Bitmap(Arc::new(Bitmap::new(
            texels, filter, wrap, to_uv,
        ))))
    }),
    ("checkerboard", |_, p| {
        Ok(TextureSpec::Checkerboard {
            color0: p.color("color0")?.unwrap_or(Vec3::splat(0.4)),
            color1: p.color("color1")?.unwrap_or(Vec3::splat(0.2)),
            to_uv: to_uv(p)?,
        })
    }),
];

/// A texture's `to_uv` (Mitsuba's default: the identity).
fn to_uv(p: &mut Plugin) -> Result<UvTransform, LoadError> {
    Ok(p.transform("to_uv")?
        .map_or(UvTransform::IDENTITY, |m| UvTransform::from_mat4(&m)))
}

/// A `<texture>` as read, before a parameter makes it one of colours or of
/// numbers.
#[derive(Clone)]
enum TextureSpec {
    Bitmap(Arc<Bitmap>),
    Checkerboard {
        color0: Vec3,
        color1: Vec3,
        to_uv: UvTransform,
    },
}

impl TextureSpec {
    /// The texture of colours.
    fn rgb(&self) -> Texture<Rgb> {
        match self {
            Self::Bitmap(bitmap) => Texture::Bitmap(Arc::clone(bitmap)),
            &Self::Checkerboard {
                color0,
                color1,
                to_uv,
            } => Texture::Checkerboard(Arc::new(Checkerboard {
                color0,
                color1,
                to_uv,
            })),
        }
    }

    /// The texture of numbers (a colour read as its luminance).
    fn scalar(&self) -> Texture<f32> {
        match self {
            Self::Bitmap(bitmap) => Texture::Bitmap(Arc::clone(bitmap)),
            &Self::Checkerboard {
                color0,
                color1,
                to_uv,
            } => Texture::Checkerboard(Arc::new(Checkerboard {
                color0: luminance(color0),
                color1: luminance(color1),
                to_uv,
            })),
        }
    }
}

/// Builds the geometry of a `<shape>` from its parameters and `to_world`.
type ShapeBuilder = fn(&Builder, &mut Plugin, &Mat4) -> Result<Geometry, LoadError>;

/// `<shape>`s.
const SHAPES: [Row<ShapeBuilder>; 6] = [
    ("obj", |b, p, to_world| {
        Ok(Geometry::Mesh(b.mesh_file(p, to_world)?))
    }),
    ("ply", |b, p, to_world| {
        Ok(Geometry::Mesh(b.mesh_file(p, to_world)?))
    }),
    ("rectangle", |_, _, to_world| {
        Ok(transform::rectangle(to_world))
    }),
    ("cube", |_, p, to_world| {
        let mut mesh = transform::cube(to_world);
        if p.boolean("face_normals")?.unwrap_or(false) {
            mesh.normals = None;
        }
        Ok(Geometry::Mesh(mesh))
    }),
    ("sphere", |_, p, to_world| {
        let center = p.vector("center")?.unwrap_or(Vec3::ZERO);
        let radius = p.float("radius")?.unwrap_or(1.0);
        transform::sphere(center, radius, to_world).map_err(|m| p.at.error(m))
    }),
    ("disk", |_, _, to_world| Ok(transform::disk(to_world))),
];

/// Builds a top-level `<emitter>`.
type EmitterBuilder = fn(&Builder, &mut Plugin) -> Result<Light, LoadError>;

/// Top-level `<emitter>`s (an `area` emitter belongs to a shape).
const EMITTERS: [Row<EmitterBuilder>; 3] = [
    ("point", |_, p| {
        let intensity = p.color("intensity")?.unwrap_or(Vec3::ONE);
        let position = match (p.vector("position")?, p.transform("to_world")?) {
            (Some(_), Some(_)) => {
                return Err(p
                    .at
                    .error("give either \"position\" or \"to_world\", not both"));
            }
            (Some(position), None) => position,
            (None, to_world) => to_world
                .unwrap_or(Mat4::IDENTITY)
                .transform_point3(Vec3::ZERO),
        };
        Ok(Light::Point(PointLight {
            position,
            intensity,
        }))
    }),
    ("constant", |_, p| {
        Ok(Light::Constant(ConstantLight {
            radiance: p.color("radiance")?.unwrap_or(Vec3::ONE),
        }))
    }),
    ("envmap", |b, p| {
        let filename = p
            .string("filename")?
            .ok_or_else(|| p.at.error("needs <string name=\"filename\">"))?;
        let scale = p.float("scale")?.unwrap_or(1.0);
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let path = b.base_dir.join(&filename);
        let image = read_image(&path).map_err(|e| p.at.error(e.to_string()))?;
        let frame = Mat3::from_mat4(to_world);
        EnvironmentMap::new(image, scale, frame, &filename)
            .map(Light::Environment)
            .map_err(|m| p.at.error(m))
    }),
];

/// Mitsuba's bsdf for a shape without one: one-sided diffuse 0.5.
pub(crate) fn default_bsdf() -> MaterialDescription {
    MaterialDescription {
        name: "default".into(),
        material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::splat(0.5)))),
    }
}

/// Mitsuba's bsdf for an emitting shape without one: black diffuse (its
/// `Shape` constructor sets the default's reflectance to 0 for emitters).
fn default_emitter_bsdf() -> MaterialDescription {
    MaterialDescription {
        name: "default (emitter)".into(),
        material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::ZERO))),
    }
}

/// Mitsuba's `hdrfilm` defaults: 768 × 576 with a Gaussian filter of σ 0.5.
fn default_film() -> FilmDescription {
    FilmDescription {
        width: 768,
        height: 576,
        filter: FilterDescription::Gaussian { stddev: 0.5 },
    }
}

/// The scene description of a read document; mesh files are relative to
/// `base_dir`, messages name `source`.
pub(super) fn build(
    document: &Document,
    base_dir: &Path,
    source: &str,
) -> Result<SceneDescription, LoadError> {
    let mut builder = Builder {
        base_dir,
        ids: Ids::default(),
        scene: Parts::default(),
        textures: HashMap::new(),
        texels: HashMap::new(),
    };
    builder.scene_children(document)?;
    Ok(builder.scene.into_description(source))
}

/// The scene as it is being assembled.
#[derive(Default)]
struct Parts {
    integrator: Option<IntegratorDescription>,
    sensor: Option<(CameraDescription, FilmDescription, u32, SamplerKind)>,
    materials: Vec<MaterialDescription>,
    bsdf_ids: HashMap<String, usize>,
    /// The defaults of shapes without a bsdf: reflectors', emitters'.
    default_materials: [Option<usize>; 2],
    shapes: Vec<ShapeDescription>,
    emitters: Vec<Light>,
}

impl Parts {
    fn into_description(self, source: &str) -> SceneDescription {
        let (camera, film, spp, sampler) = self.sensor.unwrap_or((
            CameraDescription {
                to_world: Mat4::IDENTITY,
                fov_degrees: DEFAULT_FOV_DEGREES,
                fov_axis: FovAxis::X,
                near_clip: 0.01,
                far_clip: 1e4,
            },
            default_film(),
            4,
            SamplerKind::Independent,
        ));
        SceneDescription {
            source: source.into(),
            camera,
            film,
            spp,
            sampler,
            integrator: self.integrator.unwrap_or_default(),
            materials: self.materials,
            shapes: self.shapes,
            emitters: self.emitters,
        }
    }
}

/// What builders share: where meshes are, the ids declared so far, the
/// scene, the top-level textures by id, and the texels of every image file
/// read (shared by the textures that name it).
struct Builder<'s> {
    base_dir: &'s Path,
    ids: Ids,
    scene: Parts,
    textures: HashMap<String, TextureSpec>,
    texels: HashMap<(PathBuf, bool), Arc<Texels>>,
}

impl Builder<'_> {
    /// The `<scene>` element and its children in file order.
    fn scene_children(&mut self, document: &Document) -> Result<(), LoadError> {
        let root = &document.root;
        if root.tag != "scene" {
            return Err(root.at.error("the root element must be <scene>"));
        }
        root.check_attributes(&["version"])?;
        let version = root.require("version")?;
        let mut parts = version.split('.');
        let major = parts.next().and_then(|m| m.parse::<u32>().ok());
        if major != Some(3) || parts.any(|p| p.parse::<u32>().is_err()) {
            return Err(root.at.error(format!(
                "version \"{}\" is not supported (only Mitsuba 3, \"3.x\")",
                shorten(version)
            )));
        }
        for element in &root.children {
            let tag = element.tag.as_str();
            match tag {
                "default" => element.no_children()?,
                "integrator" | "sensor" | "bsdf" | "shape" | "emitter" | "texture" => {
                    let p = &mut Plugin::read(element, &mut self.ids)?;
                    match tag {
                        "integrator" => self.integrator(p)?,
                        "sensor" => self.sensor(p)?,
                        "texture" => self.top_level_texture(p)?,
                        "bsdf" => {
                            let fallback = format!("bsdf {}", self.scene.materials.len());
                            self.material(p, fallback)?;
                        }
                        "shape" => self.shape(p)?,
                        _ => self.emitter(p)?,
                    }
                }
                "sampler" | "film" => return Err(element.at.error("must be nested in a <sensor>")),
                "rfilter" => return Err(element.at.error("must be nested in a <film>")),
                tag if PROPERTY_TAGS.contains(&tag) => {
                    return Err(element.at.error("the scene itself takes no parameters"));
                }
                tag => return Err(element.at.error(format!("unknown element <{tag}>"))),
            }
        }
        Ok(())
    }

    fn integrator(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        if self.scene.integrator.is_some() {
            return Err(p.at.error("a second <integrator>"));
        }
        // `<integrator>`s are ours by name ([`IntegratorKind::name`]), with
        // Mitsuba's parameters.
        let integrators = IntegratorKind::ALL.map(|kind| (kind.name(), kind));
        let mut integrator = IntegratorDescription {
            kind: lookup(&integrators, p)?,
            ..IntegratorDescription::default()
        };
        match integrator.kind {
            IntegratorKind::Path => {
                integrator.max_depth = p.int("max_depth")?.unwrap_or(-1);
                integrator.rr_depth = p.int("rr_depth")?.unwrap_or(5);
            }
            IntegratorKind::Direct => {
                let shading = p.int("shading_samples")?.unwrap_or(1);
                integrator.emitter_samples = p.int("emitter_samples")?.unwrap_or(shading);
                integrator.bsdf_samples = p.int("bsdf_samples")?.unwrap_or(shading);
            }
            IntegratorKind::Ao => {
                integrator.ao_samples = p.int("shading_samples")?.unwrap_or(1);
                integrator.ao_distance = p.float("ray_length")?.unwrap_or(f32::INFINITY);
            }
            IntegratorKind::Albedo | IntegratorKind::Normals => {}
        }
        integrator.hide_emitters = p.boolean("hide_emitters")?.unwrap_or(false);
        integrator.strategy = p.string("strategy")?;
        p.finish()?;
        self.scene.integrator = Some(integrator);
        Ok(())
    }

    fn sensor(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        if self.scene.sensor.is_some() {
            return Err(p.at.error("a second <sensor> (only one is supported)"));
        }
        if p.ty != "perspective" {
            return Err(p.unknown_type("perspective"));
        }
        let axes = [
            ("x", FovAxis::X),
            ("y", FovAxis::Y),
            ("smaller", FovAxis::Smaller),
            ("larger", FovAxis::Larger),
            ("diagonal", FovAxis::Diagonal),
        ];
        let camera = CameraDescription {
            fov_degrees: p.float("fov")?.unwrap_or(DEFAULT_FOV_DEGREES),
            fov_axis: p.keyword("fov_axis", &axes)?.unwrap_or(FovAxis::X),
            near_clip: p.float("near_clip")?.unwrap_or(0.01),
            far_clip: p.float("far_clip")?.unwrap_or(1e4),
            to_world: p.transform("to_world")?.unwrap_or(Mat4::IDENTITY),
        };
        let (spp, sampler) = match p.plugin("sampler")? {
            None => (4, SamplerKind::Independent),
            Some(mut sampler) => {
                let kind = lookup(&SAMPLERS, &sampler)?;
                let spp = sampler.int("sample_count")?.unwrap_or(4);
                sampler.finish()?;
                (spp, kind)
            }
        };
        let film = match p.plugin("film")? {
            None => default_film(),
            Some(mut film) => self.film(&mut film)?,
        };
        p.finish()?;
        self.scene.sensor = Some((camera, film, spp, sampler));
        Ok(())
    }

    fn film(&self, p: &mut Plugin) -> Result<FilmDescription, LoadError> {
        if p.ty != "hdrfilm" {
            return Err(p.unknown_type("hdrfilm"));
        }
        let mut film = default_film();
        film.width = p.int("width")?.unwrap_or(film.width);
        film.height = p.int("height")?.unwrap_or(film.height);
        validate::check_film_size(film.width, film.height).map_err(|m| p.at.error(m))?;
        // The image writer chooses its own format.
        p.string("pixel_format")?;
        p.string("component_format")?;
        if let Some(mut rfilter) = p.plugin("rfilter")? {
            film.filter = lookup(&FILTERS, &rfilter)?(&mut rfilter)?;
            rfilter.finish()?;
        }
        p.finish()?;
        Ok(film)
    }

    /// The material of a `<bsdf>`, named `name`, without adding it to the scene.
    fn bsdf(&mut self, p: &mut Plugin, name: &str) -> Result<Material, LoadError> {
        let material = lookup(&BSDFS, p)?(self, p, name)?;
        p.finish()?;
        Ok(material)
    }

    /// A top-level `<texture id>`, kept for the `<ref>`s to it.
    fn top_level_texture(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        let Some(id) = p.id.clone() else {
            return Err(p
                .at
                .error("a top-level <texture> needs an id to be referenced by"));
        };
        let texture = self.texture_spec(p)?;
        self.textures.insert(id, texture);
        Ok(())
    }

    /// The texture a `<texture>` describes.
    fn texture_spec(&mut self, p: &mut Plugin) -> Result<TextureSpec, LoadError> {
        let texture = lookup(&TEXTURES, p)?(self, p)?;
        p.finish()?;
        Ok(texture)
    }

    /// The parameter `name` as a nested `<texture>` or a `<ref>` to one.
    fn texture_child(
        &mut self,
        p: &mut Plugin,
        name: &str,
    ) -> Result<Option<TextureSpec>, LoadError> {
        match p.texture(name) {
            None => Ok(None),
            Some(Child::Inline(mut texture)) => self.texture_spec(&mut texture).map(Some),
            Some(Child::Ref(id, at)) => match self.textures.get(&id) {
                Some(texture) => Ok(Some(texture.clone())),
                None => Err(at.error(format!(
                    "no texture with id \"{id}\" is declared before this reference"
                ))),
            },
        }
    }

    /// The colour parameter `name`: an `<rgb>`, `<spectrum>` or `<float>`, or
    /// a texture.
    fn rgb_texture(
        &mut self,
        p: &mut Plugin,
        name: &str,
    ) -> Result<Option<Texture<Rgb>>, LoadError> {
        if let Some(c) = p.color(name)? {
            return Ok(Some(Texture::Constant(c)));
        }
        Ok(self.texture_child(p, name)?.map(|t| t.rgb()))
    }

    /// The number parameter `name`: a `<float>`, or a texture (a colour one
    /// read by its luminance).
    fn float_texture(
        &mut self,
        p: &mut Plugin,
        name: &str,
    ) -> Result<Option<Texture<f32>>, LoadError> {
        if let Some(x) = p.float(name)? {
            return Ok(Some(Texture::Constant(x)));
        }
        Ok(self.texture_child(p, name)?.map(|t| t.scalar()))
    }

    /// A conductor's complex index: a `material` preset (Mitsuba's default
    /// `none`, a perfect mirror) or `eta` and `k` (defaults 0 and 1), not both.
    fn conductor_index(
        &mut self,
        p: &mut Plugin,
    ) -> Result<(Texture<Rgb>, Texture<Rgb>), LoadError> {
        let material = p.string("material")?;
        if p.has("eta") || material.as_deref().is_none_or(|m| m == "none") {
            if material.as_deref().is_some_and(|m| m != "none") {
                return Err(p
                    .at
                    .error("give either \"material\" or \"eta\" and \"k\", not both"));
            }
            let eta = self.rgb_texture(p, "eta")?;
            let k = self.rgb_texture(p, "k")?;
            return Ok((
                eta.unwrap_or(Texture::Constant(Vec3::ZERO)),
                k.unwrap_or(Texture::Constant(Vec3::ONE)),
            ));
        }
        let name = material.unwrap_or_default();
        let (eta, k) = ior::conductor(&name).map_err(|m| p.at.error(m))?;
        Ok((Texture::Constant(eta), Texture::Constant(k)))
    }

    /// A rough model's microfacets: `distribution`, `alpha` or both
    /// `alpha_u` and `alpha_v` (Mitsuba's default 0.1), textured or not,
    /// `sample_visible`. The models take anisotropic roughness, but the
    /// loader refuses it: its axes would be the shading frame's arbitrary
    /// tangents, where Mitsuba's follow dp/du.
    fn roughness(&mut self, p: &mut Plugin) -> Result<Roughness, LoadError> {
        let distribution = distribution(p)?;
        let (alpha_u, alpha_v) = if p.has("alpha_u") || p.has("alpha_v") {
            if p.has("alpha") {
                return Err(p
                    .at
                    .error("give either \"alpha\" or \"alpha_u\" and \"alpha_v\", not both"));
            }
            match (
                self.float_texture(p, "alpha_u")?,
                self.float_texture(p, "alpha_v")?,
            ) {
                (Some(u), Some(v)) if u == v => (u, v),
                (Some(_), Some(_)) => {
                    return Err(p.at.error(
                        "anisotropic roughness (alpha_u ≠ alpha_v) is not supported: \
                         mcrender's shading frames do not follow the surface's dp/du, \
                         which orients it in Mitsuba",
                    ));
                }
                _ => return Err(p.at.error("give both \"alpha_u\" and \"alpha_v\"")),
            }
        } else {
            let alpha = self
                .float_texture(p, "alpha")?
                .unwrap_or(Texture::Constant(0.1));
            (alpha.clone(), alpha)
        };
        Ok(Roughness {
            distribution,
            alpha_u,
            alpha_v,
            sample_visible: p.boolean("sample_visible")?.unwrap_or(true),
        })
    }

    /// A dielectric's `specular_reflectance` and `specular_transmittance`
    /// (Mitsuba's defaults 1).
    fn specular_factors(
        &mut self,
        p: &mut Plugin,
    ) -> Result<(Texture<Rgb>, Texture<Rgb>), LoadError> {
        let reflectance = self.rgb_texture(p, "specular_reflectance")?;
        let transmittance = self.rgb_texture(p, "specular_transmittance")?;
        Ok((
            reflectance.unwrap_or(Texture::Constant(Vec3::ONE)),
            transmittance.unwrap_or(Texture::Constant(Vec3::ONE)),
        ))
    }

    /// Adds the material of a `<bsdf>` to the scene (registering its id) and
    /// returns its index; `fallback` names it if it has no id.
    fn material(&mut self, p: &mut Plugin, fallback: String) -> Result<usize, LoadError> {
        let id = p.id.clone();
        let name = id.clone().unwrap_or(fallback);
        let material = self.bsdf(p, &name)?;
        self.scene
            .materials
            .push(MaterialDescription { name, material });
        let index = self.scene.materials.len() - 1;
        if let Some(id) = id {
            self.scene.bsdf_ids.insert(id, index);
        }
        Ok(index)
    }

    /// The material index of `<ref id>` at `at`.
    fn resolve(&self, id: &str, at: &Position) -> Result<usize, LoadError> {
        if let Some(&index) = self.scene.bsdf_ids.get(id) {
            return Ok(index);
        }
        let message = match self.ids.tag(id) {
            Some(tag) => format!(
                "\"{id}\" is a <{tag}>, which cannot be referenced here \
                 (only top-level and shape bsdfs can)"
            ),
            None => format!("no bsdf with id \"{id}\" is declared before this reference"),
        };
        Err(at.error(message))
    }

    fn shape(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        let name =
            p.id.clone()
                .unwrap_or_else(|| format!("{} {}", p.ty, self.scene.shapes.len()));
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let flip_normals = p.boolean("flip_normals")?.unwrap_or(false);
        let geometry = lookup(&SHAPES, p)?(self, p, &to_world)?;
        let bsdf = p.child("bsdf")?;
        let emission = match p.plugin("emitter")? {
            None => None,
            Some(mut emitter) => {
                if emitter.ty != "area" {
                    return Err(emitter
                        .at
                        .error("only an area emitter can be nested in a shape"));
                }
                let radiance = emitter.color("radiance")?.unwrap_or(Vec3::ONE);
                emitter.finish()?;
                Some(radiance)
            }
        };
        let material = match bsdf {
            Some(Child::Inline(mut bsdf)) => self.material(&mut bsdf, format!("{name}.bsdf"))?,
            Some(Child::Ref(id, at)) => self.resolve(&id, &at)?,
            None => self.default_material(emission.is_some()),
        };
        p.finish()?;
        self.scene.shapes.push(ShapeDescription {
            name,
            geometry,
            material,
            emission,
            flip_normals,
        });
        Ok(())
    }

    /// The mesh of an `obj` or `ply` shape, in world space.
    fn mesh_file(&self, p: &mut Plugin, to_world: &Mat4) -> Result<TriangleMesh, LoadError> {
        let filename = p
            .string("filename")?
            .ok_or_else(|| p.at.error("needs <string name=\"filename\">"))?;
        let face_normals = p.boolean("face_normals")?.unwrap_or(false);
        let path = self.base_dir.join(&filename);
        let mut mesh = if p.ty == "obj" {
            obj::load_mesh(&path)
        } else {
            ply::load(&path)
        }
        .map_err(|e| p.at.error(e.to_string()))?;
        transform::transform_mesh(&mut mesh, to_world);
        if face_normals {
            mesh.normals = None;
        } else if mesh.normals.is_none() {
            transform::smooth_vertex_normals(&mut mesh);
        }
        Ok(mesh)
    }

    /// The index of [`default_bsdf`], or of [`default_emitter_bsdf`] for an
    /// `emitter`, added on first use.
    fn default_material(&mut self, emitter: bool) -> usize {
        let materials = &mut self.scene.materials;
        *self.scene.default_materials[usize::from(emitter)].get_or_insert_with(|| {
            materials.push(if emitter {
                default_emitter_bsdf()
            } else {
                default_bsdf()
            });
            materials.len() - 1
        })
    }

    fn emitter(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        if p.ty == "area" {
            return Err(p.at.error("an area emitter must be nested in a <shape>"));
        }
        let known = format!("{} (area inside a shape)", names(&EMITTERS));
        let build = EMITTERS
            .iter()
            .find(|(name, _)| *name == p.ty)
            .map(|&(_, build)| build)
            .ok_or_else(|| p.unknown_type(&known))?;
        let emitter = build(self, p)?;
        p.finish()?;
        self.scene.emitters.push(emitter);
        Ok(())
    }
}
