//! The plugin table of the Mitsuba loader: every plugin it knows, with the
//! parameters it takes (Mitsuba's names and defaults) and the part of the
//! scene description it builds. One row per plugin, in one table per kind of
//! element; a builder takes its parameters from the [`Plugin`] by name and
//! [`Plugin::finish`] refuses what is left.

use std::collections::{HashMap, HashSet};

use glam::{Mat3, Mat4, Vec3};
use sampling::SamplerKind;

use super::xml::{Child, Document, PROPERTY_TAGS, Plugin, Position, shorten};
use crate::bsdf::{Bsdf, Diffuse, Material, Phong, Sides};
use crate::image_io::read_image;
use crate::light::{ConstantLight, DirectionalLight, EnvironmentMap, Light, PointLight, SpotLight};
use crate::scene::description::{
    CameraDescription, CropWindow, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, IntegratorKind, MaterialDescription, Projection, SceneDescription,
    ShapeDescription,
};
use crate::scene::error::LoadError;
use crate::scene::{obj, ply, serialized, transform, validate};
use crate::shape::TriangleMesh;

/// The diagonal of the 36 × 24 mm frame that Mitsuba's `focal_length` refers to.
const FRAME_DIAGONAL_MM: f64 = 43.266_615_305_567_87;
/// Mitsuba's default `focal_length`.
const DEFAULT_FOCAL_LENGTH: &str = "50mm";

/// The field of view along the film diagonal of a lens of `focal_length`
/// ("50mm", or a number of mm) on 35 mm film, as Mitsuba's `parse_fov` gives
/// it: 2·atan(√(36² + 24²) / 2f).
fn focal_length_fov(focal_length: &str) -> Option<f32> {
    let text = focal_length.trim();
    let mm: f64 = text
        .strip_suffix("mm")
        .unwrap_or(text)
        .trim()
        .parse()
        .ok()?;
    (mm > 0.0 && mm.is_finite())
        .then(|| (2.0 * (FRAME_DIAGONAL_MM / (2.0 * mm)).atan()).to_degrees() as f32)
}

/// Film parameters that do not change the image (the output file and its
/// encoding, tone mapping of an LDR file, a log, a summation option):
/// accepted, named in one warning.
const DISPLAY_OPTIONS: [&str; 11] = [
    "file_format",
    "banner",
    "compensate",
    "attach_log",
    "gamma",
    "exposure",
    "tonemap_method",
    "key",
    "burn",
    "dithering",
    "pixel_format",
];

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

/// `<rfilter>`s, with Mitsuba's parameters and defaults.
const FILTERS: [Row<FilterBuilder>; 6] = [
    ("box", |_| Ok(FilterDescription::Box)),
    ("tent", |p| {
        Ok(FilterDescription::Tent {
            radius: p.float("radius")?.unwrap_or(1.0),
        })
    }),
    ("gaussian", |p| {
        Ok(FilterDescription::Gaussian {
            stddev: p.float("stddev")?.unwrap_or(0.5),
        })
    }),
    ("mitchell", |p| {
        Ok(FilterDescription::Mitchell {
            b: p.float("B")?.unwrap_or(1.0 / 3.0),
            c: p.float("C")?.unwrap_or(1.0 / 3.0),
        })
    }),
    ("catmullrom", |_| {
        Ok(FilterDescription::Mitchell { b: 0.0, c: 0.5 })
    }),
    ("lanczos", |p| {
        Ok(FilterDescription::Lanczos {
            lobes: p.int("lobes")?.unwrap_or(3),
        })
    }),
];

/// Builds the material of a `<bsdf>`.
type BsdfBuilder = fn(&mut Builder, &mut Plugin, &str) -> Result<Material, LoadError>;

/// `<bsdf>`s.
const BSDFS: [Row<BsdfBuilder>; 3] = [
    ("diffuse", |_, p, _| {
        let reflectance = p.color("reflectance")?.unwrap_or(Vec3::splat(0.5));
        Ok(Material::one_sided(Bsdf::Diffuse(Diffuse::new(
            reflectance,
        ))))
    }),
    ("phong", |_, p, _| {
        let diffuse = p.color("diffuse_reflectance")?.unwrap_or(Vec3::splat(0.5));
        let specular = p.color("specular_reflectance")?.unwrap_or(Vec3::splat(0.2));
        let exponent = p.float("exponent")?.unwrap_or(30.0);
        Ok(Material::one_sided(Bsdf::Phong(Phong::new(
            diffuse, specular, exponent,
        ))))
    }),
    ("twosided", |b, p, name| {
        let mut sides = Vec::new();
        for child in p.children_of("bsdf") {
            let (material, at) = match child {
                Child::Inline(mut inner) => (b.bsdf(&mut inner, name)?, inner.at.clone()),
                Child::Ref(id, at) => {
                    let index = b.resolve(&id, &at)?;
                    (b.scene.materials[index].material, at)
                }
            };
            if *material.sides() != Sides::FrontOnly {
                return Err(at.error("a twosided bsdf cannot hold another two-sided one"));
            }
            sides.push(*material.front());
        }
        match sides[..] {
            [front] => Ok(Material::new(front, Sides::Both)),
            [front, back] => Ok(Material::new(front, Sides::Back(back))),
            _ => Err(p
                .at
                .error("needs one or two nested <bsdf>s (front, then back)")),
        }
    }),
];

/// Builds the geometry of a `<shape>` from its parameters and `to_world`.
type ShapeBuilder = fn(&Builder, &mut Plugin, &Mat4) -> Result<Geometry, LoadError>;

/// `<shape>`s.
const SHAPES: [Row<ShapeBuilder>; 8] = [
    ("obj", |b, p, to_world| {
        Ok(Geometry::Mesh(b.mesh_file(p, to_world)?))
    }),
    ("ply", |b, p, to_world| {
        Ok(Geometry::Mesh(b.mesh_file(p, to_world)?))
    }),
    ("serialized", |b, p, to_world| {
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
    ("cylinder", |_, p, to_world| {
        let p0 = p.vector("p0")?.unwrap_or(Vec3::ZERO);
        let p1 = p.vector("p1")?.unwrap_or(Vec3::Z);
        let radius = p.float("radius")?.unwrap_or(1.0);
        transform::cylinder(p0, p1, radius, to_world).map_err(|m| p.at.error(m))
    }),
];

/// Builds a top-level `<emitter>`.
type EmitterBuilder = fn(&Builder, &mut Plugin) -> Result<Light, LoadError>;

/// Top-level `<emitter>`s (an `area` emitter belongs to a shape).
const EMITTERS: [Row<EmitterBuilder>; 5] = [
    ("point", |_, p| {
        let intensity = p.emission("intensity")?.unwrap_or(Vec3::ONE);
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
    ("spot", |_, p| {
        let intensity = p.emission("intensity")?.unwrap_or(Vec3::ONE);
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let cutoff = p.float("cutoff_angle")?.unwrap_or(20.0);
        let beam = p.float("beam_width")?.unwrap_or(0.75 * cutoff);
        if let Some(Child::Inline(texture)) = p.child("texture")? {
            return Err(texture.unknown_type("none yet: a spot's texture needs textures"));
        }
        Ok(Light::Spot(SpotLight {
            position: to_world.transform_point3(Vec3::ZERO),
            axis: to_world.transform_vector3(Vec3::Z).normalize_or_zero(),
            intensity,
            beam_width: beam.to_radians(),
            cutoff_angle: cutoff.to_radians(),
        }))
    }),
    ("directional", |_, p| {
        let irradiance = p.emission("irradiance")?.unwrap_or(Vec3::ONE);
        let direction = match (p.vector("direction")?, p.transform("to_world")?) {
            (Some(_), Some(_)) => {
                return Err(p
                    .at
                    .error("give either \"direction\" or \"to_world\", not both"));
            }
            (Some(direction), None) => direction,
            (None, to_world) => to_world
                .unwrap_or(Mat4::IDENTITY)
                .transform_vector3(Vec3::Z),
        };
        let direction = direction
            .try_normalize()
            .ok_or_else(|| p.at.error("the direction is zero"))?;
        Ok(Light::Directional(DirectionalLight {
            direction,
            irradiance,
        }))
    }),
    ("constant", |_, p| {
        Ok(Light::Constant(ConstantLight {
            radiance: p.emission("radiance")?.unwrap_or(Vec3::ONE),
        }))
    }),
    ("envmap", |b, p| {
        let filename = p
            .string("filename")?
            .ok_or_else(|| p.at.error("needs <string name=\"filename\">"))?;
        let scale = p.float("scale")?.unwrap_or(1.0);
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let path = b.document.resolve(&filename, &p.at);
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
/// `Shape` constructor), so that a light reflects nothing.
fn default_emitter_bsdf() -> MaterialDescription {
    MaterialDescription {
        name: "default (emitter)".into(),
        material: Material::one_sided(Bsdf::Diffuse(Diffuse::new(Vec3::ZERO))),
    }
}

/// Mitsuba's `hdrfilm` defaults: 768 × 576 with a Gaussian filter of σ 0.5.
fn default_film() -> FilmDescription {
    FilmDescription::new(768, 576, FilterDescription::Gaussian { stddev: 0.5 })
}

/// The scene description of a read document; messages name `source`.
pub(super) fn build(document: &Document, source: &str) -> Result<SceneDescription, LoadError> {
    let mut builder = Builder {
        document,
        scene: Parts::default(),
        building: HashSet::new(),
        attached: HashSet::new(),
    };
    builder.scene_children()?;
    builder.warn_about_unattached_emitters();
    let warnings = document.warnings.borrow().clone();
    Ok(builder.scene.into_description(source, warnings))
}

/// The camera of a scene without a sensor: Mitsuba's at the origin looking
/// down +z, its 50 mm lens on the film diagonal.
fn default_camera() -> CameraDescription {
    CameraDescription {
        to_world: Mat4::IDENTITY,
        fov_degrees: focal_length_fov(DEFAULT_FOCAL_LENGTH).unwrap_or(45.0),
        fov_axis: FovAxis::Diagonal,
        near_clip: 0.01,
        far_clip: 1e4,
        projection: Projection::PINHOLE,
    }
}

/// The scene as it is being assembled.
#[derive(Default)]
struct Parts {
    integrator: Option<IntegratorDescription>,
    sensor: Option<(CameraDescription, FilmDescription, u32, SamplerKind)>,
    materials: Vec<MaterialDescription>,
    bsdf_ids: HashMap<String, usize>,
    default_material: Option<usize>,
    default_emitter_material: Option<usize>,
    shapes: Vec<ShapeDescription>,
    emitters: Vec<Light>,
}

impl Parts {
    fn into_description(self, source: &str, warnings: Vec<String>) -> SceneDescription {
        let (camera, film, spp, sampler) = self.sensor.unwrap_or((
            default_camera(),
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
            warnings,
        }
    }
}

/// What builders share: the document, the scene so far, and the references
/// being followed.
struct Builder<'s> {
    document: &'s Document,
    scene: Parts,
    /// The ids of the top-level bsdfs being built (a reference cycle is an error).
    building: HashSet<String>,
    /// The ids of top-level area emitters some shape refers to.
    attached: HashSet<String>,
}

impl Builder<'_> {
    /// The `<scene>` element's children in file order. A top-level bsdf,
    /// sampler, film or area emitter with an `id` is built where it is
    /// referenced (before or after its declaration, as in Mitsuba).
    fn scene_children(&mut self) -> Result<(), LoadError> {
        let root = &self.document.root;
        for element in &root.children {
            let tag = element.tag.as_str();
            let id = element.get("id");
            match tag {
                "default" => element.no_children()?,
                "alias" => {}
                "bsdf" if id.is_some_and(|id| self.scene.bsdf_ids.contains_key(id)) => {}
                "emitter" if element.get("type") == Some("area") && id.is_some() => {}
                "sampler" | "film" | "rfilter" if id.is_some() => {}
                "integrator" | "sensor" | "bsdf" | "shape" | "emitter" | "texture" => {
                    let p = &mut Plugin::read(element, self.document)?;
                    match tag {
                        "integrator" => self.integrator(p)?,
                        "sensor" => self.sensor(p)?,
                        "bsdf" => {
                            let fallback = format!("bsdf {}", self.scene.materials.len());
                            self.material(p, fallback)?;
                        }
                        "shape" => self.shape(p)?,
                        "texture" => return Err(p.unknown_type("none yet")),
                        _ => self.emitter(p)?,
                    }
                }
                "sampler" | "film" => {
                    return Err(element
                        .at
                        .error("must be nested in a <sensor> (or have an id and be referenced)"));
                }
                "rfilter" => return Err(element.at.error("must be nested in a <film>")),
                tag if PROPERTY_TAGS.contains(&tag) => {
                    return Err(element.at.error("the scene itself takes no parameters"));
                }
                tag => return Err(element.at.error(format!("unknown element <{tag}>"))),
            }
        }
        Ok(())
    }

    /// The plugin a nested element or a `<ref>` gives: a reference names a
    /// top-level element of the same tag.
    fn referenced(&self, child: Child, tag: &str) -> Result<Plugin, LoadError> {
        match child {
            Child::Inline(plugin) => Ok(plugin),
            Child::Ref(id, at) => {
                let index = self
                    .document
                    .ids
                    .get(&id)
                    .and_then(|t| t.top_level)
                    .ok_or_else(|| {
                        at.error(format!(
                            "\"{id}\" is nested in another element: only top-level <{tag}>s \
                             can be referenced here"
                        ))
                    })?;
                Plugin::read(&self.document.root.children[index], self.document)
            }
        }
    }

    /// Warns about top-level area emitters no shape refers to (Mitsuba
    /// ignores them).
    fn warn_about_unattached_emitters(&self) {
        for element in &self.document.root.children {
            if element.tag == "emitter"
                && element.get("type") == Some("area")
                && let Some(id) = element.get("id")
                && !self.attached.contains(id)
            {
                self.document.warnings.borrow_mut().push(
                    element
                        .at
                        .warning("no shape refers to this area emitter: it is ignored"),
                );
            }
        }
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
        if !["perspective", "thinlens", "orthographic"].contains(&p.ty.as_str()) {
            return Err(p.unknown_type("perspective, thinlens, orthographic"));
        }
        let near_clip = p.float("near_clip")?.unwrap_or(0.01);
        let far_clip = p.float("far_clip")?.unwrap_or(1e4);
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let (fov_degrees, fov_axis) = if p.ty == "orthographic" {
            // No field of view: to_world's scale sets the view's size.
            (90.0, FovAxis::X)
        } else {
            if transform::scales(&to_world) {
                return Err(p.at.error(format!(
                    "a {} camera's to_world must not scale (Mitsuba refuses it too)",
                    p.ty
                )));
            }
            self.field_of_view(p)?
        };
        let focus_distance = p.float("focus_distance")?;
        let projection = match p.ty.as_str() {
            "thinlens" => {
                let radius = p.float("aperture_radius")?.ok_or_else(|| {
                    p.at.error("a thinlens camera needs <float name=\"aperture_radius\">")
                })?;
                Projection::ThinLens {
                    aperture_radius: radius,
                    focus_distance: focus_distance.unwrap_or(far_clip),
                }
            }
            "orthographic" => Projection::Orthographic,
            // Only a thin lens focuses: for a pinhole `focus_distance`
            // changes nothing (as in Mitsuba).
            _ => Projection::Perspective {
                principal_point: glam::Vec2::new(
                    p.float("principal_point_offset_x")?.unwrap_or(0.0),
                    p.float("principal_point_offset_y")?.unwrap_or(0.0),
                ),
            },
        };
        let camera = CameraDescription {
            fov_degrees,
            fov_axis,
            near_clip,
            far_clip,
            projection,
            to_world,
        };
        let (spp, sampler) = match p.child("sampler")? {
            None => (4, SamplerKind::Independent),
            Some(child) => {
                let mut sampler = self.referenced(child, "sampler")?;
                let kind = lookup(&SAMPLERS, &sampler)?;
                let spp = sampler.int("sample_count")?.unwrap_or(4);
                sampler.finish()?;
                (spp, kind)
            }
        };
        let film = match p.child("film")? {
            None => default_film(),
            Some(child) => self.film(&mut self.referenced(child, "film")?)?,
        };
        p.finish()?;
        self.scene.sensor = Some((camera, film, spp, sampler));
        Ok(())
    }

    /// Mitsuba's `parse_fov`: `fov` along `fov_axis`, or else `focal_length`
    /// (50 mm) on the film diagonal, whatever `fov_axis` says.
    fn field_of_view(&self, p: &mut Plugin) -> Result<(f32, FovAxis), LoadError> {
        let axes = [
            ("x", FovAxis::X),
            ("y", FovAxis::Y),
            ("smaller", FovAxis::Smaller),
            ("larger", FovAxis::Larger),
            ("diagonal", FovAxis::Diagonal),
        ];
        let fov = p.float("fov")?;
        let fov_axis = p.keyword("fov_axis", &axes)?;
        match (fov, p.string("focal_length")?) {
            (Some(_), Some(_)) => Err(p
                .at
                .error("give either \"fov\" or \"focal_length\", not both")),
            (Some(fov), None) => Ok((fov, fov_axis.unwrap_or(FovAxis::X))),
            (None, focal_length) => {
                let text = focal_length.as_deref().unwrap_or(DEFAULT_FOCAL_LENGTH);
                let fov = focal_length_fov(text).ok_or_else(|| {
                    p.at.error(format!(
                        "focal_length \"{}\" is not a positive length in mm",
                        shorten(text)
                    ))
                })?;
                Ok((fov, FovAxis::Diagonal))
            }
        }
    }

    fn film(&self, p: &mut Plugin) -> Result<FilmDescription, LoadError> {
        // Mitsuba 0.6's LDR film is an HDR film with tone mapping for its
        // output file; the output here is chosen by its extension.
        if p.ty != "hdrfilm" && p.ty != "ldrfilm" {
            return Err(p.unknown_type("hdrfilm, ldrfilm"));
        }
        let mut film = default_film();
        film.width = p.int("width")?.unwrap_or(film.width);
        film.height = p.int("height")?.unwrap_or(film.height);
        validate::check_film_size(film.width, film.height).map_err(|m| p.at.error(m))?;
        let crop = [
            p.int("crop_offset_x")?,
            p.int("crop_offset_y")?,
            p.int("crop_width")?,
            p.int("crop_height")?,
        ];
        if crop.iter().any(Option::is_some) {
            let [x, y, width, height] = crop;
            let (x, y) = (x.unwrap_or(0), y.unwrap_or(0));
            film.crop = Some(CropWindow {
                x,
                y,
                width: width.unwrap_or(film.width.saturating_sub(x)),
                height: height.unwrap_or(film.height.saturating_sub(y)),
            });
        }
        // Mitsuba 0.6's high_quality_edges is Mitsuba 3's sample_border.
        let border = p.boolean("sample_border")?;
        let edges = p.boolean("high_quality_edges")?;
        film.sample_border = border.or(edges).unwrap_or(false);
        p.string("component_format")?;
        let ignored: Vec<&str> = DISPLAY_OPTIONS
            .into_iter()
            .filter(|&name| p.has(name) && !(name == "pixel_format" && p.ty == "hdrfilm"))
            .collect();
        for name in DISPLAY_OPTIONS {
            p.discard(name);
        }
        if !ignored.is_empty() {
            p.warn(format!(
                "ignored {} (they change the output file, not the image; the output \
                 format follows the file's extension)",
                ignored.join(", ")
            ));
        }
        if let Some(child) = p.child("rfilter")? {
            let mut rfilter = self.referenced(child, "rfilter")?;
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

    /// The material index of the bsdf `<ref id>` at `at` names: built
    /// already, or a top-level bsdf built now.
    fn resolve(&mut self, id: &str, at: &Position) -> Result<usize, LoadError> {
        if let Some(&index) = self.scene.bsdf_ids.get(id) {
            return Ok(index);
        }
        let target = self.document.ids.get(id);
        let Some(index) = target.and_then(|t| t.top_level) else {
            let message = match target {
                Some(t) if t.tag != "bsdf" => {
                    format!("\"{id}\" is a <{}>, not a <bsdf>", t.tag)
                }
                _ => format!(
                    "\"{id}\" is nested in another element: only top-level bsdfs and those \
                     built before can be referenced"
                ),
            };
            return Err(at.error(message));
        };
        // An alias names the element by its own id.
        let element = &self.document.root.children[index];
        let id = element.get("id").unwrap_or(id);
        if let Some(&index) = self.scene.bsdf_ids.get(id) {
            return Ok(index);
        }
        if !self.building.insert(id.to_owned()) {
            return Err(at.error(format!("the reference to \"{id}\" makes a cycle")));
        }
        let mut plugin = Plugin::read(element, self.document)?;
        let material = self.material(&mut plugin, id.to_owned());
        self.building.remove(id);
        material
    }

    fn shape(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        let name =
            p.id.clone()
                .unwrap_or_else(|| format!("{} {}", p.ty, self.scene.shapes.len()));
        let to_world = p.transform("to_world")?.unwrap_or(Mat4::IDENTITY);
        let flip_normals = p.boolean("flip_normals")?.unwrap_or(false);
        let geometry = lookup(&SHAPES, p)?(self, p, &to_world)?;
        let bsdf = p.child("bsdf")?;
        let emission = match p.child("emitter")? {
            None => None,
            Some(child) => {
                if let Child::Ref(id, _) = &child {
                    self.attached.insert(id.clone());
                }
                let mut emitter = self.referenced(child, "emitter")?;
                if emitter.ty != "area" {
                    return Err(emitter
                        .at
                        .error("only an area emitter can be attached to a shape"));
                }
                let radiance = emitter.emission("radiance")?.unwrap_or(Vec3::ONE);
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

    /// The mesh of an `obj`, `ply` or `serialized` shape, in world space.
    fn mesh_file(&self, p: &mut Plugin, to_world: &Mat4) -> Result<TriangleMesh, LoadError> {
        let filename = p
            .string("filename")?
            .ok_or_else(|| p.at.error("needs <string name=\"filename\">"))?;
        let face_normals = p.boolean("face_normals")?.unwrap_or(false);
        let path = self.document.resolve(&filename, &p.at);
        let mut mesh = match p.ty.as_str() {
            "obj" => obj::load_mesh(&path).map(|(mesh, warnings)| {
                self.document.warnings.borrow_mut().extend(warnings);
                mesh
            }),
            "serialized" => {
                let index = p.int("shape_index")?.unwrap_or(0);
                serialized::load(&path, index)
            }
            _ => ply::load(&path),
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

    /// The index of [`default_bsdf`] (of [`default_emitter_bsdf`] for an
    /// `emitting` shape), added on first use.
    fn default_material(&mut self, emitting: bool) -> usize {
        let materials = &mut self.scene.materials;
        let (slot, make): (_, fn() -> MaterialDescription) = if emitting {
            (
                &mut self.scene.default_emitter_material,
                default_emitter_bsdf,
            )
        } else {
            (&mut self.scene.default_material, default_bsdf)
        };
        *slot.get_or_insert_with(|| {
            materials.push(make());
            materials.len() - 1
        })
    }

    fn emitter(&mut self, p: &mut Plugin) -> Result<(), LoadError> {
        if p.ty == "area" {
            return Err(p.at.error(
                "an area emitter must be nested in a <shape> (or have an id that a shape refers to)",
            ));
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
