//! The mechanics of Mitsuba's XML format, independent of any plugin: the
//! document read into a tree of owned elements (with `<default>`s and `$name`
//! substitution applied, and each element's file, line and description kept
//! for messages), parameter elements turned into typed values (numbers,
//! colours, points, transforms), and plugin elements into [`Plugin`]s whose
//! parameters a builder takes by name — what it leaves is an error.

use std::collections::{HashMap, HashSet};
use std::rc::Rc;

use glam::{Mat3, Mat4, Vec3};
use roxmltree::{Node, ParsingOptions};

use super::{MAX_FILE_BYTES, MAX_NESTING, MAX_SUBSTITUTED_BYTES, MAX_XML_NODES};
use crate::scene::error::LoadError;
use crate::scene::{transform, validate};

/// The elements that are plugins (they have a `type`).
pub(super) const PLUGIN_TAGS: [&str; 8] = [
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
pub(super) const PROPERTY_TAGS: [&str; 9] = [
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

/// Where an element is written: its file and line, and the element itself
/// (`<tag name="…" type="…" id="…">`), which every message about it names.
#[derive(Clone, Debug)]
pub(super) struct Position {
    file: Rc<str>,
    line: u32,
    /// Byte offset in the file: the order of elements on one line.
    offset: usize,
    element: String,
}

impl Position {
    /// An error at this element.
    pub(super) fn error(&self, message: impl Into<String>) -> LoadError {
        LoadError {
            location: format!("{}:{}: {}", self.file, self.line, self.element),
            message: message.into(),
        }
    }
}

/// An element of a scene file: its attributes (`$`-substituted, except a
/// `<default>`'s), its element children, and where it is.
#[derive(Debug)]
pub(super) struct Element {
    pub(super) tag: String,
    attributes: Vec<(String, String)>,
    pub(super) children: Vec<Element>,
    pub(super) at: Position,
}

impl Element {
    /// The attribute `key`.
    pub(super) fn get(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The attribute `key`, which must be given.
    pub(super) fn require(&self, key: &str) -> Result<&str, LoadError> {
        self.get(key)
            .ok_or_else(|| self.at.error(format!("missing attribute \"{key}\"")))
    }

    /// Checks that every attribute is one of `allowed`.
    pub(super) fn check_attributes(&self, allowed: &[&str]) -> Result<(), LoadError> {
        match self
            .attributes
            .iter()
            .find(|(k, _)| !allowed.contains(&k.as_str()))
        {
            Some((key, _)) => Err(self.at.error(format!(
                "unexpected attribute \"{key}\" (allowed: {})",
                allowed.join(", ")
            ))),
            None => Ok(()),
        }
    }

    /// Checks that the element has no element children.
    pub(super) fn no_children(&self) -> Result<(), LoadError> {
        match self.children.first() {
            Some(child) => Err(child
                .at
                .error(format!("cannot be nested in <{}>", self.tag))),
            None => Ok(()),
        }
    }
}

/// A scene document read into elements.
pub(super) struct Document {
    /// The `<scene>` element.
    pub(super) root: Element,
}

/// Reads `text` (named `source` in messages) with the `-D` `overrides`.
/// `<default>`s are collected first, so that a `$name` may precede its
/// declaration; an override must be declared or used.
pub(super) fn read(
    text: &str,
    source: &str,
    overrides: &[(String, String)],
) -> Result<Document, LoadError> {
    let whole_file = |message: String| LoadError {
        location: source.into(),
        message,
    };
    if text.len() > MAX_FILE_BYTES {
        return Err(whole_file(super::too_large()));
    }
    let options = ParsingOptions {
        nodes_limit: MAX_XML_NODES,
        ..ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => {
            whole_file(format!("has more than {MAX_XML_NODES} XML nodes"))
        }
        e => LoadError {
            location: format!("{source}:{}", e.pos().row),
            message: format!("invalid XML: {e}"),
        },
    })?;
    let mut reader = Reader {
        file: source.into(),
        params: overrides.iter().cloned().collect(),
        declared: HashSet::new(),
        used: HashSet::new(),
        substituted: 0,
    };
    let root = doc.root_element();
    reader.collect_defaults(root)?;
    let root = reader.element(root, 0)?;
    for (name, _) in overrides {
        if !reader.declared.contains(name) && !reader.used.contains(name) {
            return Err(whole_file(format!(
                "parameter \"{name}\" is given but neither declared by a <default> nor used"
            )));
        }
    }
    Ok(Document { root })
}

/// The state of reading one document into elements.
struct Reader {
    file: Rc<str>,
    /// `$name` values: overrides, then defaults not overridden.
    params: HashMap<String, String>,
    /// Names declared by `<default>`.
    declared: HashSet<String>,
    /// The parameters some attribute referred to.
    used: HashSet<String>,
    /// Bytes inserted by `$name` substitution so far.
    substituted: usize,
}

impl Reader {
    fn position(&self, node: Node) -> Position {
        Position {
            file: self.file.clone(),
            line: node.document().text_pos_at(node.range().start).row,
            offset: node.range().start,
            element: describe(node),
        }
    }

    /// The `<default name value>` children of the root, before anything is
    /// substituted.
    fn collect_defaults(&mut self, root: Node) -> Result<(), LoadError> {
        for node in root.children().filter(|n| n.tag_name().name() == "default") {
            let at = self.position(node);
            if let Some(a) = node
                .attributes()
                .find(|a| !["name", "value"].contains(&a.name()))
            {
                return Err(at.error(format!(
                    "unexpected attribute \"{}\" (allowed: name, value)",
                    a.name()
                )));
            }
            let (Some(name), Some(value)) = (node.attribute("name"), node.attribute("value"))
            else {
                return Err(at.error("needs \"name\" and \"value\""));
            };
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(at.error("the name must be letters, digits and '_'"));
            }
            if !self.declared.insert(name.to_owned()) {
                return Err(at.error(format!("\"{name}\" is declared twice")));
            }
            self.params
                .entry(name.to_owned())
                .or_insert_with(|| value.to_owned());
        }
        Ok(())
    }

    /// `node`, `depth` levels below the root, and everything inside it; text
    /// other than whitespace is an error, and so are plugins nested deeper
    /// than [`MAX_NESTING`] (before anything deeper is read: the depth of
    /// the recursion is bounded).
    fn element(&mut self, node: Node, depth: usize) -> Result<Element, LoadError> {
        let at = self.position(node);
        let tag = node.tag_name().name();
        // Below the deepest plugin: its parameters, and a transform's operations.
        if depth > MAX_NESTING && (PLUGIN_TAGS.contains(&tag) || depth > MAX_NESTING + 2) {
            return Err(at.error(format!("plugins are nested more than {MAX_NESTING} deep")));
        }
        if let Some(text) = node
            .children()
            .filter(Node::is_text)
            .filter_map(|c| c.text())
            .find(|t| !t.trim().is_empty())
        {
            return Err(at.error(format!("unexpected text {:?}", text.trim())));
        }
        let tag = tag.to_owned();
        let attributes = if tag == "default" {
            node.attributes()
                .map(|a| (a.name().to_owned(), a.value().to_owned()))
                .collect()
        } else {
            node.attributes()
                .map(|a| Ok((a.name().to_owned(), self.substitute(&at, a.value())?)))
                .collect::<Result<_, LoadError>>()?
        };
        let children = node
            .children()
            .filter(Node::is_element)
            .map(|child| self.element(child, depth + 1))
            .collect::<Result<_, _>>()?;
        Ok(Element {
            tag,
            attributes,
            children,
            at,
        })
    }

    /// `text` with each `$name` replaced by its parameter's value.
    fn substitute(&mut self, at: &Position, text: &str) -> Result<String, LoadError> {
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
                "" => at.error("'$' is not followed by a parameter name"),
                _ => at.error(format!("undefined parameter ${name}")),
            })?;
            self.substituted += value.len();
            if self.substituted > MAX_SUBSTITUTED_BYTES {
                return Err(at.error(format!(
                    "$name substitution inserts more than {} MiB in all",
                    MAX_SUBSTITUTED_BYTES >> 20
                )));
            }
            out += value;
            self.used.insert(name.into());
            rest = &after[len..];
        }
        Ok(out + rest)
    }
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
pub(super) fn shorten(text: &str) -> String {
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

// ----- Values -----

/// A parameter value as its element gave it.
pub(super) enum Value {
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
pub(super) struct Prop {
    name: String,
    value: Value,
    tag: String,
    at: Position,
}

/// The numbers of `text`, each finite.
fn numbers(at: &Position, text: &str) -> Result<Vec<f32>, LoadError> {
    tokens(text)
        .map(|t| match t.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(at.error(format!("\"{}\" is not a finite number", shorten(t)))),
            Err(_) => Err(at.error(format!("cannot parse \"{}\" as a number", shorten(t)))),
        })
        .collect()
}

fn number(at: &Position, text: &str) -> Result<f32, LoadError> {
    match numbers(at, text)?[..] {
        [x] => Ok(x),
        _ => Err(at.error(format!("expected one number, found \"{}\"", shorten(text)))),
    }
}

/// Three numbers, or one for all three if `broadcast`.
fn vec3(at: &Position, text: &str, broadcast: bool) -> Result<Vec3, LoadError> {
    match numbers(at, text)?[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        [x] if broadcast => Ok(Vec3::splat(x)),
        _ if broadcast => Err(at.error(format!(
            "expected 1 or 3 numbers, found \"{}\"",
            shorten(text)
        ))),
        _ => Err(at.error(format!("expected 3 numbers, found \"{}\"", shorten(text)))),
    }
}

/// A vector from `value` (1 or 3 numbers) or from `x`, `y`, `z`: each
/// `default` where absent, or all required if `default` is `None`.
fn xyz(element: &Element, default: Option<f32>) -> Result<Vec3, LoadError> {
    let at = &element.at;
    let components = ["x", "y", "z"].map(|k| element.get(k));
    if let Some(value) = element.get("value") {
        if components.iter().any(Option::is_some) {
            return Err(at.error("cannot mix \"value\" with \"x\"/\"y\"/\"z\""));
        }
        return vec3(at, value, true);
    }
    let mut v = [0.0; 3];
    for ((slot, text), key) in v.iter_mut().zip(components).zip(["x", "y", "z"]) {
        *slot = match (text, default) {
            (Some(text), _) => number(at, text)?,
            (None, Some(d)) => d,
            (None, None) => return Err(at.error(format!("missing attribute \"{key}\""))),
        };
    }
    Ok(Vec3::from(v))
}

/// A parameter element (`<float>`, `<rgb>`, `<transform>`, …).
fn property(element: &Element) -> Result<Prop, LoadError> {
    let tag = element.tag.as_str();
    let at = &element.at;
    match tag {
        "point" | "vector" => element.check_attributes(&["name", "value", "x", "y", "z"])?,
        "transform" => element.check_attributes(&["name"])?,
        _ => element.check_attributes(&["name", "value"])?,
    }
    let name = element.require("name")?.to_owned();
    if tag != "transform" {
        element.no_children()?;
    }
    let value = || element.require("value");
    let value = match tag {
        "float" => Value::Float(number(at, value()?)?),
        "integer" => {
            let text = value()?;
            Value::Integer(text.trim().parse().map_err(|_| {
                at.error(format!("cannot parse \"{}\" as an integer", shorten(text)))
            })?)
        }
        "boolean" => Value::Boolean(match value()?.trim().to_ascii_lowercase().as_str() {
            "true" => true,
            "false" => false,
            other => return Err(at.error(format!("\"{}\" is not true or false", shorten(other)))),
        }),
        "string" => Value::String(value()?.to_owned()),
        "rgb" => Value::Color(vec3(at, value()?, true)?),
        "spectrum" => {
            let text = value()?;
            if tokens(text).count() != 1 {
                return Err(at.error("only a constant spectrum (one number) is supported"));
            }
            Value::Color(Vec3::splat(number(at, text)?))
        }
        "point" | "vector" => Value::Vector(xyz(element, None)?),
        _ => Value::Transform(transform_of(element)?),
    };
    Ok(Prop {
        name,
        value,
        tag: tag.to_owned(),
        at: at.clone(),
    })
}

/// A `<transform>`: its operations composed in file order.
fn transform_of(element: &Element) -> Result<Mat4, LoadError> {
    let mut m = Mat4::IDENTITY;
    for op in &element.children {
        op.no_children()?;
        let at = &op.at;
        let step = match op.tag.as_str() {
            "matrix" => {
                op.check_attributes(&["value"])?;
                let n = numbers(at, op.require("value")?)?;
                match n.len() {
                    16 => Mat4::from_cols_slice(&n).transpose(),
                    9 => Mat4::from_mat3(Mat3::from_cols_slice(&n).transpose()),
                    len => return Err(at.error(format!("expects 16 (or 9) numbers, found {len}"))),
                }
            }
            "lookat" => {
                op.check_attributes(&["origin", "target", "up"])?;
                let origin = vec3(at, op.require("origin")?, false)?;
                let target = vec3(at, op.require("target")?, false)?;
                let up = op
                    .get("up")
                    .map_or(Ok(Vec3::ZERO), |up| vec3(at, up, false))?;
                transform::look_at(origin, target, up).ok_or_else(|| {
                    at.error("origin equals target, or up is parallel to the view direction")
                })?
            }
            "translate" => {
                op.check_attributes(&["value", "x", "y", "z"])?;
                Mat4::from_translation(xyz(op, Some(0.0))?)
            }
            "scale" => {
                op.check_attributes(&["value", "x", "y", "z"])?;
                Mat4::from_scale(xyz(op, Some(1.0))?)
            }
            "rotate" => {
                op.check_attributes(&["value", "x", "y", "z", "angle"])?;
                let angle = number(at, op.require("angle")?)?;
                transform::rotation(xyz(op, Some(0.0))?, angle)
                    .ok_or_else(|| at.error("the rotation axis is zero"))?
            }
            other => {
                return Err(at.error(format!(
                    "<{other}> is not a transform operation \
                     (matrix, lookat, translate, scale, rotate)"
                )));
            }
        };
        // Each operation applies after the ones before it.
        m = step * m;
    }
    validate::affine(m).map_err(|message| element.at.error(message))
}

// ----- Plugins -----

/// A plugin element (`<shape>`, `<bsdf>`, …) with its parameters and nested
/// plugins, which its builder takes by name; what is left over is an error
/// ([`Plugin::finish`]).
pub(super) struct Plugin {
    pub(super) tag: String,
    pub(super) ty: String,
    pub(super) id: Option<String>,
    props: Vec<Prop>,
    nested: Vec<Plugin>,
    /// `<ref id>` children, with their positions.
    refs: Vec<(String, Position)>,
    pub(super) at: Position,
}

/// A nested plugin given inline or as a reference to a top-level one.
pub(super) enum Child {
    Inline(Plugin),
    Ref(String, Position),
}

/// Every `id` seen so far, with the tag that declared it.
#[derive(Default)]
pub(super) struct Ids(HashMap<String, String>);

impl Ids {
    /// The tag of the element that declared `id`.
    pub(super) fn tag(&self, id: &str) -> Option<&str> {
        self.0.get(id).map(String::as_str)
    }
}

impl Plugin {
    /// `element` and everything inside it; its `id` (if any) is registered
    /// in `ids`.
    pub(super) fn read(element: &Element, ids: &mut Ids) -> Result<Self, LoadError> {
        let at = &element.at;
        element.check_attributes(&["type", "id", "name"])?;
        let ty = element.require("type")?.to_owned();
        let id = element.get("id").map(str::to_owned);
        if let Some(id) = &id
            && let Some(previous) = ids.0.insert(id.clone(), element.tag.clone())
        {
            return Err(at.error(format!("id \"{id}\" is already used by a <{previous}>")));
        }
        let mut plugin = Plugin {
            tag: element.tag.clone(),
            ty,
            id,
            props: Vec::new(),
            nested: Vec::new(),
            refs: Vec::new(),
            at: at.clone(),
        };
        for child in &element.children {
            match child.tag.as_str() {
                tag if PROPERTY_TAGS.contains(&tag) => {
                    let prop = property(child)?;
                    if plugin.props.iter().any(|p| p.name == prop.name) {
                        return Err(child
                            .at
                            .error(format!("a second value for \"{}\"", prop.name)));
                    }
                    plugin.props.push(prop);
                }
                tag if PLUGIN_TAGS.contains(&tag) => plugin.nested.push(Plugin::read(child, ids)?),
                "ref" => {
                    child.check_attributes(&["id", "name"])?;
                    child.no_children()?;
                    plugin
                        .refs
                        .push((child.require("id")?.to_owned(), child.at.clone()));
                }
                tag => return Err(child.at.error(format!("unknown element <{tag}>"))),
            }
        }
        Ok(plugin)
    }

    /// The error for a type this tag does not have, listing the `known` ones.
    pub(super) fn unknown_type(&self, known: &str) -> LoadError {
        self.at.error(format!(
            "unknown <{}> type \"{}\" (supported: {known})",
            self.tag,
            shorten(&self.ty)
        ))
    }

    /// Removes and returns the parameter `name`.
    fn take(&mut self, name: &str) -> Option<Prop> {
        let index = self.props.iter().position(|p| p.name == name)?;
        Some(self.props.swap_remove(index))
    }

    /// Takes parameter `name`, converted by `convert` (`None`: a wrong type).
    fn typed<T>(
        &mut self,
        name: &str,
        expected: &str,
        convert: impl FnOnce(Value) -> Option<T>,
    ) -> Result<Option<T>, LoadError> {
        let Some(prop) = self.take(name) else {
            return Ok(None);
        };
        let Prop { value, tag, at, .. } = prop;
        convert(value)
            .map(Some)
            .ok_or_else(|| at.error(format!("\"{name}\" must be {expected}, not <{tag}>")))
    }

    /// A `<float>` (or an `<integer>`).
    pub(super) fn float(&mut self, name: &str) -> Result<Option<f32>, LoadError> {
        self.typed(name, "a <float>", |v| match v {
            Value::Float(x) => Some(x),
            Value::Integer(i) => Some(i as f32),
            _ => None,
        })
    }

    /// An `<integer>` that must fit `T`.
    pub(super) fn int<T: TryFrom<i64>>(&mut self, name: &str) -> Result<Option<T>, LoadError> {
        let at = self
            .props
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.at.clone());
        let value = self.typed(name, "an <integer>", |v| match v {
            Value::Integer(i) => Some(i),
            _ => None,
        })?;
        match (value, at) {
            (Some(i), Some(at)) => T::try_from(i)
                .map(Some)
                .map_err(|_| at.error(format!("\"{name}\" = {i} is out of range"))),
            _ => Ok(None),
        }
    }

    /// A `<boolean>`.
    pub(super) fn boolean(&mut self, name: &str) -> Result<Option<bool>, LoadError> {
        self.typed(name, "a <boolean>", |v| match v {
            Value::Boolean(b) => Some(b),
            _ => None,
        })
    }

    /// A `<string>`.
    pub(super) fn string(&mut self, name: &str) -> Result<Option<String>, LoadError> {
        self.typed(name, "a <string>", |v| match v {
            Value::String(s) => Some(s),
            _ => None,
        })
    }

    /// A `<string>` that must be one of `choices`.
    pub(super) fn keyword<T: Copy>(
        &mut self,
        name: &str,
        choices: &[(&str, T)],
    ) -> Result<Option<T>, LoadError> {
        let at = self
            .props
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.at.clone());
        let (Some(word), Some(at)) = (self.string(name)?, at) else {
            return Ok(None);
        };
        match choices.iter().find(|(w, _)| *w == word) {
            Some(&(_, value)) => Ok(Some(value)),
            None => {
                let words: Vec<_> = choices.iter().map(|(w, _)| *w).collect();
                Err(at.error(format!(
                    "\"{}\" is not one of {}",
                    shorten(&word),
                    words.join(", ")
                )))
            }
        }
    }

    /// A colour: `<rgb>`, `<spectrum>` or a `<float>` grey.
    pub(super) fn color(&mut self, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.typed(name, "an <rgb>, <spectrum> or <float>", |v| match v {
            Value::Color(c) => Some(c),
            Value::Float(x) => Some(Vec3::splat(x)),
            _ => None,
        })
    }

    /// A `<point>` or `<vector>`.
    pub(super) fn vector(&mut self, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.typed(name, "a <point>", |v| match v {
            Value::Vector(p) => Some(p),
            _ => None,
        })
    }

    /// A `<transform>`.
    pub(super) fn transform(&mut self, name: &str) -> Result<Option<Mat4>, LoadError> {
        self.typed(name, "a <transform>", |v| match v {
            Value::Transform(m) => Some(m),
            _ => None,
        })
    }

    /// Takes the nested `<tag>` plugin; a second one is an error.
    pub(super) fn plugin(&mut self, tag: &str) -> Result<Option<Plugin>, LoadError> {
        let mut found: Vec<_> = self.nested.extract_if(.., |n| n.tag == tag).collect();
        if let Some(second) = found.get(1) {
            return Err(second
                .at
                .error(format!("a second <{tag}> (one is allowed here)")));
        }
        Ok(found.pop())
    }

    /// Takes the nested `<tag>` plugin or `<ref>`; a second one is an error.
    pub(super) fn child(&mut self, tag: &str) -> Result<Option<Child>, LoadError> {
        let inline = self.plugin(tag)?;
        let refs = std::mem::take(&mut self.refs);
        let second = match (&inline, &refs[..]) {
            (Some(_), [(_, at), ..]) | (None, [_, (_, at), ..]) => Some(at),
            _ => None,
        };
        if let Some(at) = second {
            return Err(at.error(format!("a second {tag} (one is allowed here)")));
        }
        Ok(inline
            .map(Child::Inline)
            .or_else(|| refs.into_iter().next().map(|(id, at)| Child::Ref(id, at))))
    }

    /// Checks that every parameter and nested element was used.
    pub(super) fn finish(&self) -> Result<(), LoadError> {
        let what = format!("<{} type=\"{}\">", self.tag, self.ty);
        if let Some(prop) = self.props.iter().min_by_key(|p| p.at.offset) {
            return Err(prop
                .at
                .error(format!("{what} takes no parameter \"{}\"", prop.name)));
        }
        let nested = self
            .nested
            .iter()
            .map(|n| &n.at)
            .chain(self.refs.iter().map(|r| &r.1));
        if let Some(at) = nested.min_by_key(|at| at.offset) {
            return Err(at.error(format!("cannot be nested in {what}")));
        }
        Ok(())
    }
}
