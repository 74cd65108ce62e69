//! The plugin table of the Mitsuba loader: every plugin it knows, with the
//! parameters it takes (Mitsuba's names and defaults) and the part of the
//! scene description it builds. One row per plugin, in one table per kind of
//! element; a builder takes its parameters from the [`Plugin`] by name and
//! [`Plugin::finish`] refuses what is left.

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat3, Mat4, Vec3};
use sampling::SamplerKind;

use super::xml::{Child, Document, Ids, PROPERTY_TAGS, Plugin, Position, shorten};
use crate::bsdf::{Bsdf, Diffuse, Material, Phong, Sides};
use crate::image_io::read_image;
use crate::light::{ConstantLight, EnvironmentMap, Light, PointLight};
use crate::scene::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, IntegratorKind, MaterialDescription, SceneDescription, ShapeDescription,
};
use crate::scene::error::LoadError;
use crate::scene::{obj, ply, transform, validate};
use crate::shape::TriangleMesh;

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
        let inner = match p.child("bsdf")? {
            Some(Child::Inline(mut inner)) => b.bsdf(&mut inner, name)?,
            Some(Child::Ref(id, at)) => b.scene.materials[b.resolve(&id, &at)?].material,
            None => return Err(p.at.error("needs one nested <bsdf> or <ref>")),
        };
        Ok(Material::new(*inner.front(), Sides::Both))
    }),
];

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
    default_material: Option<usize>,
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

/// What builders share: where meshes are, the ids declared so far, the scene.
struct Builder<'s> {
    base_dir: &'s Path,
    ids: Ids,
    scene: Parts,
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
                "integrator" | "sensor" | "bsdf" | "shape" | "emitter" => {
                    let p = &mut Plugin::read(element, &mut self.ids)?;
                    match tag {
                        "integrator" => self.integrator(p)?,
                        "sensor" => self.sensor(p)?,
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
        let material = match p.child("bsdf")? {
            Some(Child::Inline(mut bsdf)) => self.material(&mut bsdf, format!("{name}.bsdf"))?,
            Some(Child::Ref(id, at)) => self.resolve(&id, &at)?,
            None => self.default_material(),
        };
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

    /// The index of [`default_bsdf`], added on first use.
    fn default_material(&mut self) -> usize {
        let materials = &mut self.scene.materials;
        *self.scene.default_material.get_or_insert_with(|| {
            materials.push(default_bsdf());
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
