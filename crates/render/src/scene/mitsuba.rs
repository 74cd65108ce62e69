//! Mitsuba 3 XML scene files: the subset of DESIGN.md §5, with Mitsuba's
//! defaults and its strictness.
//!
//! Supported (anything else is an error naming the file, line and element):
//!
//! - `<scene version="3.x">`; `<default name value>` and `$name` in any
//!   attribute value; overrides (`-D name=value`) win over defaults. As in
//!   Mitsuba, an override need not be declared but must then be used.
//!   Defaults are collected first, so a `$name` may precede its `<default>`.
//! - `<integrator>`: `path` (`max_depth` −1, `rr_depth` 5), `direct`
//!   (`shading_samples` 1, `emitter_samples` and `bsdf_samples` defaulting to
//!   it), the debug `albedo` and `normals`; all take `hide_emitters` (false)
//!   and mcrender's `<string name="strategy">`. None given: `path`.
//! - `<sensor type="perspective">`: `fov` (39.5978°, a 50 mm lens on 36 mm
//!   film), `fov_axis` (x), `near_clip` (0.01), `far_clip` (10⁴), `to_world`;
//!   a nested `<sampler>` (`sample_count`, 4) whose type maps to ours:
//!   independent → independent, stratified and multijitter → stratified,
//!   ldsampler → sobol (orthogonal and others are an error) and `<film type="hdrfilm">` (`width` 768,
//!   `height` 576, `pixel_format` and `component_format` accepted and left to
//!   the output writer, `<rfilter>` box or gaussian with `stddev` 0.5, the
//!   default). No sensor: that camera at the origin looking down +z.
//! - `<bsdf>`: `diffuse` (`reflectance` 0.5), `phong` (ours:
//!   `diffuse_reflectance` 0.5, `specular_reflectance` 0.2, `exponent` 30),
//!   `twosided` around one bsdf; colours as `<rgb>` (one or three numbers),
//!   `<float>` or a constant `<spectrum>`. Top level with an `id`, referenced
//!   by `<ref id>` after their declaration, or nested in a shape.
//! - `<shape>`: `obj`, `ply` (`filename` relative to the scene file,
//!   `face_normals`), `rectangle`, `disk`, `cube` (`face_normals`), `sphere`
//!   (`center` 0, `radius` 1); all take `to_world` and `flip_normals`. A
//!   shape without bsdf gets diffuse 0.5. Meshes without normals get
//!   Mitsuba's smooth vertex normals unless `face_normals` is true. A nested
//!   `<emitter type="area">` (`radiance` 1) makes it a light.
//! - Top-level `<emitter>`: `point` (`intensity` 1, `position` or
//!   `to_world`), `constant` (`radiance` 1).
//! - `<transform>`: `matrix` (16 numbers row-major, or 9 for the linear
//!   part), `lookat` (origin, target, optional up), `translate`, `scale`,
//!   `rotate` (degrees); in file order, each applied after the ones before
//!   (M = T_last · … · T_first). It must be affine and invertible.
//!
//! Every number must be finite; a parameter a plugin does not take, a second
//! value of one parameter, an element that does not belong, a file larger than
//! [`MAX_FILE_BYTES`], more than [`MAX_XML_NODES`] nodes, plugins nested
//! deeper than [`MAX_NESTING`] or `$name` substitutions inserting more than
//! [`MAX_SUBSTITUTED_BYTES`] are errors.

use std::cell::{Cell, RefCell};
use std::collections::{HashMap, HashSet};
use std::path::Path;

use glam::{Mat3, Mat4, Vec3};
use roxmltree::{Document, Node, ParsingOptions};
use sampling::SamplerKind;

use super::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, IntegratorKind, MaterialDescription, SceneDescription, ShapeDescription,
};
use super::error::LoadError;
use super::{obj, ply, transform, validate};
use crate::bsdf::{Bsdf, Diffuse, Material, Phong, Sides};
use crate::light::{ConstantLight, Light, PointLight};
use crate::shape::TriangleMesh;

/// The largest scene file read (meshes live in their own files).
pub const MAX_FILE_BYTES: usize = 16 << 20;
/// The most XML nodes (elements, texts, comments) a scene may have.
pub const MAX_XML_NODES: u32 = 1 << 20;
/// The deepest nesting of plugins (`<scene>` is level 0).
pub const MAX_NESTING: usize = 16;
/// The most bytes `$name` substitution may insert into a scene's attributes
/// in all, so that a long `<default>` used many times cannot fill memory.
pub const MAX_SUBSTITUTED_BYTES: usize = MAX_FILE_BYTES;

/// Mitsuba's default field of view: its 50 mm lens on 36 mm film, 2·atan(36/100).
const DEFAULT_FOV_DEGREES: f32 = 39.597_755;

/// The elements that are plugins (they have a `type`).
const PLUGIN_TAGS: [&str; 8] = [
    "integrator",
    "sensor",
    "sampler",
    "film",
    "rfilter",
    "bsdf",
    "shape",
    "emitter",
];
/// The elements that are named parameters of a plugin.
const PROPERTY_TAGS: [&str; 9] = [
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "spectrum",
    "point",
    "vector",
    "transform",
];

fn too_large() -> String {
    format!("is larger than {} MiB", MAX_FILE_BYTES >> 20)
}

/// Loads a Mitsuba 3 scene file with `-D name=value` overrides.
pub fn load(path: &Path, overrides: &[(String, String)]) -> Result<SceneDescription, LoadError> {
    let bytes = crate::input::read_bytes(path, MAX_FILE_BYTES as u64)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| LoadError::file(path, "is not UTF-8 text"))?;
    let base_dir = path.parent().unwrap_or(Path::new(""));
    load_str(&text, base_dir, &path.display().to_string(), overrides)
}

/// Loads a Mitsuba 3 scene from `text`; mesh file names are relative to
/// `base_dir` and errors name `source_name`.
pub fn load_str(
    text: &str,
    base_dir: &Path,
    source_name: &str,
    overrides: &[(String, String)],
) -> Result<SceneDescription, LoadError> {
    let whole_file = |message: String| LoadError {
        location: source_name.into(),
        message,
    };
    if text.len() > MAX_FILE_BYTES {
        return Err(whole_file(too_large()));
    }
    let options = ParsingOptions {
        nodes_limit: MAX_XML_NODES,
        ..ParsingOptions::default()
    };
    let doc = Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => {
            whole_file(format!("has more than {MAX_XML_NODES} XML nodes"))
        }
        e => LoadError {
            location: format!("{source_name}:{}", e.pos().row),
            message: format!("invalid XML: {e}"),
        },
    })?;
    let mut loader = Loader {
        source: source_name,
        base_dir,
        params: overrides.iter().cloned().collect(),
        used: RefCell::default(),
        substituted: Cell::default(),
        ids: RefCell::default(),
        scene: Parts::default(),
    };
    loader.scene(doc.root_element())?;
    for (name, _) in overrides {
        if !loader.scene.declared.contains(name) && !loader.used.borrow().contains(name) {
            return Err(whole_file(format!(
                "parameter \"{name}\" is given but neither declared by a <default> nor used"
            )));
        }
    }
    Ok(loader.scene.into_description(source_name))
}

/// A parameter value as its element gave it.
enum Value {
    Float(f32),
    Integer(i64),
    Boolean(bool),
    String(String),
    /// `<rgb>` or a constant `<spectrum>`.
    Color(Vec3),
    /// `<point>` or `<vector>`.
    Vector(Vec3),
    Transform(Mat4),
}

/// A named parameter of a plugin.
struct Prop<'a, 'i> {
    name: String,
    value: Value,
    node: Node<'a, 'i>,
}

/// A plugin element (`<shape>`, `<bsdf>`, …) with its parameters and nested
/// plugins, which its builder takes by name; what is left over is an error.
struct Plugin<'a, 'i> {
    node: Node<'a, 'i>,
    ty: String,
    id: Option<String>,
    props: Vec<Prop<'a, 'i>>,
    nested: Vec<Plugin<'a, 'i>>,
    /// `<ref id>` children, with their elements.
    refs: Vec<(String, Node<'a, 'i>)>,
}

/// A shape's or twosided's bsdf: inline or a reference.
enum BsdfChild<'a, 'i> {
    Inline(Plugin<'a, 'i>),
    Ref(String, Node<'a, 'i>),
}

/// `<tag name="…" type="…" id="…">` for messages.
fn describe(node: Node) -> String {
    let mut text = format!("<{}", node.tag_name().name());
    for key in ["name", "type", "id"] {
        if let Some(value) = node.attribute(key) {
            text += &format!(" {key}=\"{}\"", shorten(value));
        }
    }
    text + ">"
}

/// `text`, cut to its first 64 characters (then "…"), so that one line of a
/// message never quotes a huge value.
fn shorten(text: &str) -> String {
    const SHOWN: usize = 64;
    match text.char_indices().nth(SHOWN) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_owned(),
    }
}

/// Numbers separated by commas and/or whitespace, as Mitsuba writes lists.
fn tokens(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
}

/// The attributes of one element, `$`-substituted.
struct Attributes<'a, 'i> {
    node: Node<'a, 'i>,
    values: HashMap<&'i str, String>,
}

impl Attributes<'_, '_> {
    fn get(&self, key: &str) -> Option<&str> {
        self.values.get(key).map(String::as_str)
    }
}

/// The scene as it is being assembled.
#[derive(Default)]
struct Parts {
    /// Names declared by `<default>`.
    declared: HashSet<String>,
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

struct Loader<'s> {
    source: &'s str,
    base_dir: &'s Path,
    /// `$name` values: overrides, then defaults not overridden.
    params: HashMap<String, String>,
    /// The parameters some attribute referred to.
    used: RefCell<HashSet<String>>,
    /// Bytes inserted by `$name` substitution so far.
    substituted: Cell<usize>,
    /// Every `id` seen so far, with the tag that declared it.
    ids: RefCell<HashMap<String, String>>,
    scene: Parts,
}

impl Loader<'_> {
    // ----- Errors and attributes -----

    fn error(&self, node: Node, message: impl Into<String>) -> LoadError {
        let line = node.document().text_pos_at(node.range().start).row;
        LoadError {
            location: format!("{}:{line}: {}", self.source, describe(node)),
            message: message.into(),
        }
    }

    /// `text` with each `$name` replaced by its parameter's value.
    fn substitute(&self, node: Node, text: &str) -> Result<String, LoadError> {
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(dollar) = rest.find('$') {
            out += &rest[..dollar];
            let after = &rest[dollar + 1..];
            let len = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..len];
            let value = self.params.get(name).ok_or_else(|| match name {
                "" => self.error(node, "'$' is not followed by a parameter name"),
                _ => self.error(node, format!("undefined parameter ${name}")),
            })?;
            let substituted = self.substituted.get() + value.len();
            if substituted > MAX_SUBSTITUTED_BYTES {
                return Err(self.error(
                    node,
                    format!(
                        "$name substitution inserts more than {} MiB in all",
                        MAX_SUBSTITUTED_BYTES >> 20
                    ),
                ));
            }
            self.substituted.set(substituted);
            out += value;
            self.used.borrow_mut().insert(name.into());
            rest = &after[len..];
        }
        Ok(out + rest)
    }

    /// Checks that every attribute of `node` is one of `allowed`.
    fn check_attribute_names(&self, node: Node, allowed: &[&str]) -> Result<(), LoadError> {
        match node.attributes().find(|a| !allowed.contains(&a.name())) {
            Some(a) => Err(self.error(
                node,
                format!(
                    "unexpected attribute \"{}\" (allowed: {})",
                    a.name(),
                    allowed.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    /// The `$`-substituted attributes of `node`, each one of `allowed`.
    fn attributes<'a, 'i>(
        &self,
        node: Node<'a, 'i>,
        allowed: &[&str],
    ) -> Result<Attributes<'a, 'i>, LoadError> {
        self.check_attribute_names(node, allowed)?;
        let values = node
            .attributes()
            .map(|a| Ok((a.name(), self.substitute(node, a.value())?)))
            .collect::<Result<_, LoadError>>()?;
        Ok(Attributes { node, values })
    }

    fn require<'v>(&self, attributes: &'v Attributes, key: &str) -> Result<&'v str, LoadError> {
        attributes
            .get(key)
            .ok_or_else(|| self.error(attributes.node, format!("missing attribute \"{key}\"")))
    }

    /// The element children of `node`; text other than whitespace is an error.
    fn elements<'a, 'i>(&self, node: Node<'a, 'i>) -> Result<Vec<Node<'a, 'i>>, LoadError> {
        let mut texts = node
            .children()
            .filter(Node::is_text)
            .filter_map(|c| c.text());
        if let Some(text) = texts.find(|t| !t.trim().is_empty()) {
            return Err(self.error(node, format!("unexpected text {:?}", text.trim())));
        }
        Ok(node.children().filter(Node::is_element).collect())
    }

    fn no_children(&self, node: Node) -> Result<(), LoadError> {
        match self.elements(node)?.first() {
            Some(child) => Err(self.error(
                *child,
                format!("cannot be nested in <{}>", node.tag_name().name()),
            )),
            None => Ok(()),
        }
    }

    // ----- Numbers -----

    fn numbers(&self, node: Node, text: &str) -> Result<Vec<f32>, LoadError> {
        tokens(text)
            .map(|t| match t.parse::<f32>() {
                Ok(x) if x.is_finite() => Ok(x),
                Ok(_) => {
                    Err(self.error(node, format!("\"{}\" is not a finite number", shorten(t))))
                }
                Err(_) => {
                    Err(self.error(node, format!("cannot parse \"{}\" as a number", shorten(t))))
                }
            })
            .collect()
    }

    fn number(&self, node: Node, text: &str) -> Result<f32, LoadError> {
        match self.numbers(node, text)?[..] {
            [x] => Ok(x),
            _ => Err(self.error(
                node,
                format!("expected one number, found \"{}\"", shorten(text)),
            )),
        }
    }

    /// Three numbers, or one for all three if `broadcast`.
    fn vec3(&self, node: Node, text: &str, broadcast: bool) -> Result<Vec3, LoadError> {
        match self.numbers(node, text)?[..] {
            [x, y, z] => Ok(Vec3::new(x, y, z)),
            [x] if broadcast => Ok(Vec3::splat(x)),
            _ if broadcast => Err(self.error(
                node,
                format!("expected 1 or 3 numbers, found \"{}\"", shorten(text)),
            )),
            _ => Err(self.error(
                node,
                format!("expected 3 numbers, found \"{}\"", shorten(text)),
            )),
        }
    }

    /// A vector from `value` (1 or 3 numbers) or from `x`, `y`, `z`: each
    /// `default` where absent, or all required if `default` is `None`.
    fn xyz(&self, attributes: &Attributes, default: Option<f32>) -> Result<Vec3, LoadError> {
        let node = attributes.node;
        let components = ["x", "y", "z"].map(|k| attributes.get(k));
        if let Some(value) = attributes.get("value") {
            if components.iter().any(Option::is_some) {
                return Err(self.error(node, "cannot mix \"value\" with \"x\"/\"y\"/\"z\""));
            }
            return self.vec3(node, value, true);
        }
        let mut v = [0.0; 3];
        for ((slot, text), key) in v.iter_mut().zip(components).zip(["x", "y", "z"]) {
            *slot = match (text, default) {
                (Some(text), _) => self.number(node, text)?,
                (None, Some(d)) => d,
                (None, None) => {
                    return Err(self.error(node, format!("missing attribute \"{key}\"")));
                }
            };
        }
        Ok(Vec3::from(v))
    }

    // ----- Elements to values -----

    /// A parameter element (`<float>`, `<rgb>`, `<transform>`, …).
    fn property<'a, 'i>(&self, node: Node<'a, 'i>) -> Result<Prop<'a, 'i>, LoadError> {
        let tag = node.tag_name().name();
        let attributes = match tag {
            "point" | "vector" => self.attributes(node, &["name", "value", "x", "y", "z"])?,
            "transform" => self.attributes(node, &["name"])?,
            _ => self.attributes(node, &["name", "value"])?,
        };
        let name = self.require(&attributes, "name")?.to_owned();
        if tag != "transform" {
            self.no_children(node)?;
        }
        let value = || self.require(&attributes, "value");
        let value = match tag {
            "float" => Value::Float(self.number(node, value()?)?),
            "integer" => {
                let text = value()?;
                Value::Integer(text.trim().parse().map_err(|_| {
                    self.error(
                        node,
                        format!("cannot parse \"{}\" as an integer", shorten(text)),
                    )
                })?)
            }
            "boolean" => Value::Boolean(match value()?.trim().to_ascii_lowercase().as_str() {
                "true" => true,
                "false" => false,
                other => {
                    return Err(
                        self.error(node, format!("\"{}\" is not true or false", shorten(other)))
                    );
                }
            }),
            "string" => Value::String(value()?.to_owned()),
            "rgb" => Value::Color(self.vec3(node, value()?, true)?),
            "spectrum" => {
                let text = value()?;
                if tokens(text).count() != 1 {
                    return Err(
                        self.error(node, "only a constant spectrum (one number) is supported")
                    );
                }
                Value::Color(Vec3::splat(self.number(node, text)?))
            }
            "point" | "vector" => Value::Vector(self.xyz(&attributes, None)?),
            _ => Value::Transform(self.transform(node)?),
        };
        Ok(Prop { name, value, node })
    }

    /// A `<transform>`: its operations composed in file order.
    fn transform(&self, node: Node) -> Result<Mat4, LoadError> {
        let mut m = Mat4::IDENTITY;
        for op in self.elements(node)? {
            self.no_children(op)?;
            let step = match op.tag_name().name() {
                "matrix" => {
                    let a = self.attributes(op, &["value"])?;
                    let n = self.numbers(op, self.require(&a, "value")?)?;
                    match n.len() {
                        16 => Mat4::from_cols_slice(&n).transpose(),
                        9 => Mat4::from_mat3(Mat3::from_cols_slice(&n).transpose()),
                        len => {
                            return Err(
                                self.error(op, format!("expects 16 (or 9) numbers, found {len}"))
                            );
                        }
                    }
                }
                "lookat" => {
                    let a = self.attributes(op, &["origin", "target", "up"])?;
                    let origin = self.vec3(op, self.require(&a, "origin")?, false)?;
                    let target = self.vec3(op, self.require(&a, "target")?, false)?;
                    let up = a
                        .get("up")
                        .map_or(Ok(Vec3::ZERO), |up| self.vec3(op, up, false))?;
                    transform::look_at(origin, target, up).ok_or_else(|| {
                        self.error(
                            op,
                            "origin equals target, or up is parallel to the view direction",
                        )
                    })?
                }
                "translate" => {
                    let a = self.attributes(op, &["value", "x", "y", "z"])?;
                    Mat4::from_translation(self.xyz(&a, Some(0.0))?)
                }
                "scale" => {
                    let a = self.attributes(op, &["value", "x", "y", "z"])?;
                    Mat4::from_scale(self.xyz(&a, Some(1.0))?)
                }
                "rotate" => {
                    let a = self.attributes(op, &["value", "x", "y", "z", "angle"])?;
                    let angle = self.number(op, self.require(&a, "angle")?)?;
                    transform::rotation(self.xyz(&a, Some(0.0))?, angle)
                        .ok_or_else(|| self.error(op, "the rotation axis is zero"))?
                }
                other => {
                    return Err(self.error(
                        op,
                        format!(
                            "<{other}> is not a transform operation \
                             (matrix, lookat, translate, scale, rotate)"
                        ),
                    ));
                }
            };
            // Each operation applies after the ones before it.
            m = step * m;
        }
        validate::check_affine(&m).map_err(|message| self.error(node, message))?;
        Ok(m)
    }

    /// A plugin element and everything inside it, `depth` levels below `<scene>`.
    fn plugin<'a, 'i>(
        &self,
        node: Node<'a, 'i>,
        depth: usize,
    ) -> Result<Plugin<'a, 'i>, LoadError> {
        if depth > MAX_NESTING {
            return Err(self.error(
                node,
                format!("plugins are nested more than {MAX_NESTING} deep"),
            ));
        }
        let attributes = self.attributes(node, &["type", "id", "name"])?;
        let ty = self.require(&attributes, "type")?.to_owned();
        let id = attributes.get("id").map(str::to_owned);
        if let Some(id) = &id {
            let tag = node.tag_name().name().to_owned();
            if let Some(previous) = self.ids.borrow_mut().insert(id.clone(), tag) {
                return Err(self.error(
                    node,
                    format!("id \"{id}\" is already used by a <{previous}>"),
                ));
            }
        }
        let mut plugin = Plugin {
            node,
            ty,
            id,
            props: Vec::new(),
            nested: Vec::new(),
            refs: Vec::new(),
        };
        for child in self.elements(node)? {
            match child.tag_name().name() {
                tag if PROPERTY_TAGS.contains(&tag) => {
                    let prop = self.property(child)?;
                    if plugin.props.iter().any(|p| p.name == prop.name) {
                        return Err(
                            self.error(child, format!("a second value for \"{}\"", prop.name))
                        );
                    }
                    plugin.props.push(prop);
                }
                tag if PLUGIN_TAGS.contains(&tag) => {
                    plugin.nested.push(self.plugin(child, depth + 1)?)
                }
                "ref" => {
                    let a = self.attributes(child, &["id", "name"])?;
                    self.no_children(child)?;
                    plugin
                        .refs
                        .push((self.require(&a, "id")?.to_owned(), child));
                }
                tag => return Err(self.error(child, format!("unknown element <{tag}>"))),
            }
        }
        Ok(plugin)
    }

    // ----- The scene -----

    fn scene(&mut self, root: Node) -> Result<(), LoadError> {
        if root.tag_name().name() != "scene" {
            return Err(self.error(root, "the root element must be <scene>"));
        }
        let attributes = self.attributes(root, &["version"])?;
        let version = self.require(&attributes, "version")?;
        let mut parts = version.split('.');
        let major = parts.next().and_then(|m| m.parse::<u32>().ok());
        if major != Some(3) || parts.any(|p| p.parse::<u32>().is_err()) {
            let message = format!(
                "version \"{}\" is not supported (only Mitsuba 3, \"3.x\")",
                shorten(version)
            );
            return Err(self.error(root, message));
        }
        let children = self.elements(root)?;
        // Defaults first, so that `$name` may be used anywhere.
        for &node in children.iter().filter(|n| n.tag_name().name() == "default") {
            self.check_attribute_names(node, &["name", "value"])?;
            self.no_children(node)?;
            let (Some(name), Some(value)) = (node.attribute("name"), node.attribute("value"))
            else {
                return Err(self.error(node, "needs \"name\" and \"value\""));
            };
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(self.error(node, "the name must be letters, digits and '_'"));
            }
            if !self.scene.declared.insert(name.to_owned()) {
                return Err(self.error(node, format!("\"{name}\" is declared twice")));
            }
            self.params
                .entry(name.to_owned())
                .or_insert_with(|| value.to_owned());
        }
        for node in children {
            match node.tag_name().name() {
                "default" => {}
                "integrator" => self.integrator(self.plugin(node, 1)?)?,
                "sensor" => self.sensor(self.plugin(node, 1)?)?,
                "bsdf" => {
                    let fallback = format!("bsdf {}", self.scene.materials.len());
                    self.material(self.plugin(node, 1)?, fallback)?;
                }
                "shape" => self.shape(self.plugin(node, 1)?)?,
                "emitter" => self.emitter(self.plugin(node, 1)?)?,
                "sampler" | "film" => return Err(self.error(node, "must be nested in a <sensor>")),
                "rfilter" => return Err(self.error(node, "must be nested in a <film>")),
                tag if PROPERTY_TAGS.contains(&tag) => {
                    return Err(self.error(node, "the scene itself takes no parameters"));
                }
                tag => return Err(self.error(node, format!("unknown element <{tag}>"))),
            }
        }
        Ok(())
    }

    fn unknown_type(&self, plugin: &Plugin, known: &str) -> LoadError {
        let tag = plugin.node.tag_name().name();
        self.error(
            plugin.node,
            format!(
                "unknown <{tag}> type \"{}\" (supported: {known})",
                shorten(&plugin.ty)
            ),
        )
    }

    fn integrator(&mut self, mut p: Plugin) -> Result<(), LoadError> {
        if self.scene.integrator.is_some() {
            return Err(self.error(p.node, "a second <integrator>"));
        }
        let kind = match p.ty.as_str() {
            "path" => IntegratorKind::Path,
            "direct" => IntegratorKind::Direct,
            "albedo" => IntegratorKind::Albedo,
            "normals" => IntegratorKind::Normals,
            _ => return Err(self.unknown_type(&p, "path, direct, albedo, normals")),
        };
        let mut integrator = IntegratorDescription {
            kind,
            ..IntegratorDescription::default()
        };
        match integrator.kind {
            IntegratorKind::Path => {
                integrator.max_depth = p.int(self, "max_depth")?.unwrap_or(-1);
                integrator.rr_depth = p.int(self, "rr_depth")?.unwrap_or(5);
            }
            IntegratorKind::Direct => {
                let shading = p.int(self, "shading_samples")?.unwrap_or(1);
                integrator.emitter_samples = p.int(self, "emitter_samples")?.unwrap_or(shading);
                integrator.bsdf_samples = p.int(self, "bsdf_samples")?.unwrap_or(shading);
            }
            IntegratorKind::Albedo | IntegratorKind::Normals => {}
        }
        integrator.hide_emitters = p.boolean(self, "hide_emitters")?.unwrap_or(false);
        integrator.strategy = p.string(self, "strategy")?;
        p.finish(self)?;
        self.scene.integrator = Some(integrator);
        Ok(())
    }

    fn sensor(&mut self, mut p: Plugin) -> Result<(), LoadError> {
        if self.scene.sensor.is_some() {
            return Err(self.error(p.node, "a second <sensor> (only one is supported)"));
        }
        if p.ty != "perspective" {
            return Err(self.unknown_type(&p, "perspective"));
        }
        let axes = [
            ("x", FovAxis::X),
            ("y", FovAxis::Y),
            ("smaller", FovAxis::Smaller),
            ("larger", FovAxis::Larger),
            ("diagonal", FovAxis::Diagonal),
        ];
        let camera = CameraDescription {
            fov_degrees: p.float(self, "fov")?.unwrap_or(DEFAULT_FOV_DEGREES),
            fov_axis: p.keyword(self, "fov_axis", &axes)?.unwrap_or(FovAxis::X),
            near_clip: p.float(self, "near_clip")?.unwrap_or(0.01),
            far_clip: p.float(self, "far_clip")?.unwrap_or(1e4),
            to_world: p.transform(self, "to_world")?.unwrap_or(Mat4::IDENTITY),
        };
        let (spp, sampler) = match p.plugin(self, "sampler")? {
            None => (4, SamplerKind::Independent),
            Some(mut sampler) => {
                // Mitsuba's samplers, mapped to ours (docs/samplers.md).
                let kind = match sampler.ty.as_str() {
                    "independent" => SamplerKind::Independent,
                    "stratified" | "multijitter" => SamplerKind::Stratified,
                    "ldsampler" => SamplerKind::Sobol,
                    _ => {
                        return Err(self.unknown_type(
                            &sampler,
                            "independent, stratified, multijitter, ldsampler",
                        ));
                    }
                };
                let spp = sampler.int(self, "sample_count")?.unwrap_or(4);
                sampler.finish(self)?;
                (spp, kind)
            }
        };
        let film = match p.plugin(self, "film")? {
            None => default_film(),
            Some(film) => self.film(film)?,
        };
        p.finish(self)?;
        self.scene.sensor = Some((camera, film, spp, sampler));
        Ok(())
    }

    fn film(&self, mut p: Plugin) -> Result<FilmDescription, LoadError> {
        if p.ty != "hdrfilm" {
            return Err(self.unknown_type(&p, "hdrfilm"));
        }
        let mut film = default_film();
        film.width = p.int(self, "width")?.unwrap_or(film.width);
        film.height = p.int(self, "height")?.unwrap_or(film.height);
        validate::check_film_size(film.width, film.height).map_err(|m| self.error(p.node, m))?;
        // The image writer chooses its own format.
        p.string(self, "pixel_format")?;
        p.string(self, "component_format")?;
        if let Some(mut rfilter) = p.plugin(self, "rfilter")? {
            film.filter = match rfilter.ty.as_str() {
                "box" => FilterDescription::Box,
                "gaussian" => FilterDescription::Gaussian {
                    stddev: rfilter.float(self, "stddev")?.unwrap_or(0.5),
                },
                _ => return Err(self.unknown_type(&rfilter, "box, gaussian")),
            };
            rfilter.finish(self)?;
        }
        p.finish(self)?;
        Ok(film)
    }

    /// Builds the material of a `<bsdf>` without adding it to the scene.
    fn bsdf_model(
        &mut self,
        mut p: Plugin,
        name: String,
    ) -> Result<MaterialDescription, LoadError> {
        let material = match p.ty.as_str() {
            "diffuse" => {
                let reflectance = p.color(self, "reflectance")?.unwrap_or(Vec3::splat(0.5));
                Material::one_sided(Bsdf::Diffuse(Diffuse::new(reflectance)))
            }
            "phong" => {
                let diffuse = p
                    .color(self, "diffuse_reflectance")?
                    .unwrap_or(Vec3::splat(0.5));
                let specular = p
                    .color(self, "specular_reflectance")?
                    .unwrap_or(Vec3::splat(0.2));
                let exponent = p.float(self, "exponent")?.unwrap_or(30.0);
                Material::one_sided(Bsdf::Phong(Phong::new(diffuse, specular, exponent)))
            }
            "twosided" => {
                let inner = match p.bsdf(self)? {
                    Some(BsdfChild::Inline(inner)) => self.bsdf_model(inner, name.clone())?,
                    Some(BsdfChild::Ref(id, node)) => {
                        self.scene.materials[self.resolve(&id, node)?].clone()
                    }
                    None => return Err(self.error(p.node, "needs one nested <bsdf> or <ref>")),
                };
                Material::new(*inner.material.front(), Sides::Both)
            }
            _ => return Err(self.unknown_type(&p, "diffuse, phong, twosided")),
        };
        p.finish(self)?;
        Ok(MaterialDescription { name, material })
    }

    /// Adds the material of a `<bsdf>` to the scene (registering its id) and
    /// returns its index; `fallback` names it if it has no id.
    fn material(&mut self, p: Plugin, fallback: String) -> Result<usize, LoadError> {
        let id = p.id.clone();
        let material = self.bsdf_model(p, id.clone().unwrap_or(fallback))?;
        self.scene.materials.push(material);
        let index = self.scene.materials.len() - 1;
        if let Some(id) = id {
            self.scene.bsdf_ids.insert(id, index);
        }
        Ok(index)
    }

    /// The material index of `<ref id>`.
    fn resolve(&self, id: &str, node: Node) -> Result<usize, LoadError> {
        if let Some(&index) = self.scene.bsdf_ids.get(id) {
            return Ok(index);
        }
        let message = match self.ids.borrow().get(id) {
            Some(tag) => format!(
                "\"{id}\" is a <{tag}>, which cannot be referenced here \
                 (only top-level and shape bsdfs can)"
            ),
            None => format!("no bsdf with id \"{id}\" is declared before this reference"),
        };
        Err(self.error(node, message))
    }

    fn shape(&mut self, mut p: Plugin) -> Result<(), LoadError> {
        let name =
            p.id.clone()
                .unwrap_or_else(|| format!("{} {}", p.ty, self.scene.shapes.len()));
        let to_world = p.transform(self, "to_world")?.unwrap_or(Mat4::IDENTITY);
        let flip_normals = p.boolean(self, "flip_normals")?.unwrap_or(false);
        let geometry = match p.ty.as_str() {
            "rectangle" => transform::rectangle(&to_world),
            "disk" => transform::disk(&to_world),
            "sphere" => {
                let center = p.vector(self, "center")?.unwrap_or(Vec3::ZERO);
                let radius = p.float(self, "radius")?.unwrap_or(1.0);
                transform::sphere(center, radius, &to_world).map_err(|m| self.error(p.node, m))?
            }
            "cube" => {
                let mut mesh = transform::cube(&to_world);
                if p.boolean(self, "face_normals")?.unwrap_or(false) {
                    mesh.normals = None;
                }
                Geometry::Mesh(mesh)
            }
            "obj" | "ply" => Geometry::Mesh(self.mesh_file(&mut p, &to_world)?),
            _ => return Err(self.unknown_type(&p, "obj, ply, rectangle, cube, sphere, disk")),
        };
        let material = match p.bsdf(self)? {
            Some(BsdfChild::Inline(bsdf)) => self.material(bsdf, format!("{name}.bsdf"))?,
            Some(BsdfChild::Ref(id, node)) => self.resolve(&id, node)?,
            None => self.default_material(),
        };
        let emission = match p.plugin(self, "emitter")? {
            None => None,
            Some(mut emitter) => {
                if emitter.ty != "area" {
                    return Err(self.error(
                        emitter.node,
                        "only an area emitter can be nested in a shape",
                    ));
                }
                let radiance = emitter.color(self, "radiance")?.unwrap_or(Vec3::ONE);
                emitter.finish(self)?;
                Some(radiance)
            }
        };
        p.finish(self)?;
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
            .string(self, "filename")?
            .ok_or_else(|| self.error(p.node, "needs <string name=\"filename\">"))?;
        let face_normals = p.boolean(self, "face_normals")?.unwrap_or(false);
        let path = self.base_dir.join(&filename);
        let mut mesh = if p.ty == "obj" {
            obj::load_mesh(&path)
        } else {
            ply::load(&path)
        }
        .map_err(|e| self.error(p.node, e.to_string()))?;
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

    fn emitter(&mut self, mut p: Plugin) -> Result<(), LoadError> {
        let emitter = match p.ty.as_str() {
            "point" => {
                let intensity = p.color(self, "intensity")?.unwrap_or(Vec3::ONE);
                let position = match (p.vector(self, "position")?, p.transform(self, "to_world")?) {
                    (Some(_), Some(_)) => {
                        return Err(self
                            .error(p.node, "give either \"position\" or \"to_world\", not both"));
                    }
                    (Some(position), None) => position,
                    (None, to_world) => to_world
                        .unwrap_or(Mat4::IDENTITY)
                        .transform_point3(Vec3::ZERO),
                };
                Light::Point(PointLight {
                    position,
                    intensity,
                })
            }
            "constant" => Light::Constant(ConstantLight {
                radiance: p.color(self, "radiance")?.unwrap_or(Vec3::ONE),
            }),
            "area" => return Err(self.error(p.node, "an area emitter must be nested in a <shape>")),
            _ => return Err(self.unknown_type(&p, "point, constant (area inside a shape)")),
        };
        p.finish(self)?;
        self.scene.emitters.push(emitter);
        Ok(())
    }
}

impl<'a, 'i> Plugin<'a, 'i> {
    /// Removes and returns the parameter `name`.
    fn take(&mut self, name: &str) -> Option<Prop<'a, 'i>> {
        let index = self.props.iter().position(|p| p.name == name)?;
        Some(self.props.swap_remove(index))
    }

    /// Takes parameter `name`, converted by `convert` (`None`: a wrong type).
    fn typed<T>(
        &mut self,
        loader: &Loader,
        name: &str,
        expected: &str,
        convert: impl FnOnce(Value) -> Option<T>,
    ) -> Result<Option<T>, LoadError> {
        let Some(prop) = self.take(name) else {
            return Ok(None);
        };
        let tag = prop.node.tag_name().name();
        convert(prop.value).map(Some).ok_or_else(|| {
            loader.error(
                prop.node,
                format!("\"{name}\" must be {expected}, not <{tag}>"),
            )
        })
    }

    fn float(&mut self, loader: &Loader, name: &str) -> Result<Option<f32>, LoadError> {
        self.typed(loader, name, "a <float>", |v| match v {
            Value::Float(x) => Some(x),
            Value::Integer(i) => Some(i as f32),
            _ => None,
        })
    }

    /// An `<integer>` that must fit `T`.
    fn int<T: TryFrom<i64>>(
        &mut self,
        loader: &Loader,
        name: &str,
    ) -> Result<Option<T>, LoadError> {
        let node = self.props.iter().find(|p| p.name == name).map(|p| p.node);
        let value = self.typed(loader, name, "an <integer>", |v| match v {
            Value::Integer(i) => Some(i),
            _ => None,
        })?;
        match (value, node) {
            (Some(i), Some(node)) => T::try_from(i)
                .map(Some)
                .map_err(|_| loader.error(node, format!("\"{name}\" = {i} is out of range"))),
            _ => Ok(None),
        }
    }

    fn boolean(&mut self, loader: &Loader, name: &str) -> Result<Option<bool>, LoadError> {
        self.typed(loader, name, "a <boolean>", |v| match v {
            Value::Boolean(b) => Some(b),
            _ => None,
        })
    }

    fn string(&mut self, loader: &Loader, name: &str) -> Result<Option<String>, LoadError> {
        self.typed(loader, name, "a <string>", |v| match v {
            Value::String(s) => Some(s),
            _ => None,
        })
    }

    /// A `<string>` that must be one of `choices`.
    fn keyword<T: Copy>(
        &mut self,
        loader: &Loader,
        name: &str,
        choices: &[(&str, T)],
    ) -> Result<Option<T>, LoadError> {
        let node = self.props.iter().find(|p| p.name == name).map(|p| p.node);
        let (Some(word), Some(node)) = (self.string(loader, name)?, node) else {
            return Ok(None);
        };
        match choices.iter().find(|(w, _)| *w == word) {
            Some(&(_, value)) => Ok(Some(value)),
            None => {
                let words: Vec<_> = choices.iter().map(|(w, _)| *w).collect();
                Err(loader.error(
                    node,
                    format!("\"{}\" is not one of {}", shorten(&word), words.join(", ")),
                ))
            }
        }
    }

    /// A colour: `<rgb>`, `<spectrum>` or a `<float>` grey.
    fn color(&mut self, loader: &Loader, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.typed(
            loader,
            name,
            "an <rgb>, <spectrum> or <float>",
            |v| match v {
                Value::Color(c) => Some(c),
                Value::Float(x) => Some(Vec3::splat(x)),
                _ => None,
            },
        )
    }

    /// A `<point>` or `<vector>`.
    fn vector(&mut self, loader: &Loader, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.typed(loader, name, "a <point>", |v| match v {
            Value::Vector(p) => Some(p),
            _ => None,
        })
    }

    fn transform(&mut self, loader: &Loader, name: &str) -> Result<Option<Mat4>, LoadError> {
        self.typed(loader, name, "a <transform>", |v| match v {
            Value::Transform(m) => Some(m),
            _ => None,
        })
    }

    /// Takes the nested `<tag>` plugin; a second one is an error.
    fn plugin(&mut self, loader: &Loader, tag: &str) -> Result<Option<Plugin<'a, 'i>>, LoadError> {
        let mut found: Vec<_> = self
            .nested
            .extract_if(.., |n| n.node.tag_name().name() == tag)
            .collect();
        if let Some(second) = found.get(1) {
            return Err(loader.error(
                second.node,
                format!("a second <{tag}> (one is allowed here)"),
            ));
        }
        Ok(found.pop())
    }

    /// Takes the nested `<bsdf>` or `<ref>`; a second one is an error.
    fn bsdf(&mut self, loader: &Loader) -> Result<Option<BsdfChild<'a, 'i>>, LoadError> {
        let inline = self.plugin(loader, "bsdf")?;
        let refs = std::mem::take(&mut self.refs);
        let second = match (&inline, &refs[..]) {
            (Some(_), [(_, node), ..]) | (None, [_, (_, node), ..]) => Some(*node),
            _ => None,
        };
        if let Some(node) = second {
            return Err(loader.error(node, "a second bsdf (one is allowed here)"));
        }
        Ok(inline.map(BsdfChild::Inline).or_else(|| {
            refs.into_iter()
                .next()
                .map(|(id, node)| BsdfChild::Ref(id, node))
        }))
    }

    /// Checks that every parameter and nested element was used.
    fn finish(self, loader: &Loader) -> Result<(), LoadError> {
        let what = format!("<{} type=\"{}\">", self.node.tag_name().name(), self.ty);
        if let Some(prop) = self.props.iter().min_by_key(|p| p.node.range().start) {
            return Err(loader.error(
                prop.node,
                format!("{what} takes no parameter \"{}\"", prop.name),
            ));
        }
        let nested = self
            .nested
            .iter()
            .map(|n| n.node)
            .chain(self.refs.iter().map(|r| r.1));
        if let Some(node) = nested.min_by_key(|n| n.range().start) {
            return Err(loader.error(node, format!("cannot be nested in {what}")));
        }
        Ok(())
    }
}
