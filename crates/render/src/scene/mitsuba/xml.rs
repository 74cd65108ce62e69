//! The mechanics of Mitsuba's XML format, independent of any plugin: the
//! documents read into a tree of owned elements (`<include>`d files spliced
//! in, `<path>`s added to the search path, `<default>`s and `$name`
//! substitution applied, files of versions 0.x upgraded as Mitsuba 3 does,
//! each element's file, line and description kept for messages), every `id`
//! and `<alias>` indexed, parameter elements turned into typed values
//! (numbers, colours and spectra, points, transforms), and plugin elements
//! into [`Plugin`]s whose parameters a builder takes by name — what it leaves
//! is an error.

mod upgrade;

use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use glam::{Mat3, Mat4, Vec3};
use roxmltree::{Node, ParsingOptions};

use super::spectrum::{self, Intent, Spectrum};
use super::{MAX_FILE_BYTES, MAX_INCLUDE_DEPTH, MAX_NESTING, MAX_SUBSTITUTED_BYTES, MAX_XML_NODES};
use crate::scene::error::LoadError;
use crate::scene::{transform, validate};

/// The elements that are plugins (they have a `type`).
pub(super) const PLUGIN_TAGS: [&str; 9] = [
    "integrator",
    "sensor",
    "sampler",
    "film",
    "rfilter",
    "bsdf",
    "shape",
    "emitter",
    "texture",
];

/// The elements that are named parameters of a plugin.
pub(super) const PROPERTY_TAGS: [&str; 11] = [
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "srgb",
    "spectrum",
    "blackbody",
    "point",
    "vector",
    "transform",
];

/// Where an element is written: its file (and that file's folder) and line,
/// and the element itself (`<tag name="…" type="…" id="…">`), which every
/// message about it names.
#[derive(Clone, Debug)]
pub(super) struct Position {
    file: Rc<str>,
    dir: Rc<Path>,
    line: u32,
    /// Order in the documents: the order of elements on one line, and across files.
    offset: usize,
    element: String,
}

impl Position {
    /// An error at this element.
    pub(super) fn error(&self, message: impl Into<String>) -> LoadError {
        LoadError {
            location: self.to_string(),
            message: message.into(),
        }
    }

    /// A warning about this element, as one line.
    pub(super) fn warning(&self, message: impl std::fmt::Display) -> String {
        format!("{self}: {message}")
    }
}

impl std::fmt::Display for Position {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.element)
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

/// What an `id` (or an `<alias>` of one) names.
#[derive(Clone, Debug)]
pub(super) struct Target {
    /// The tag of the element (`bsdf`, `emitter`, …).
    pub(super) tag: String,
    /// Its index among the root's children, if it is a top-level element.
    pub(super) top_level: Option<usize>,
}

/// Every `id` of a document (and its aliases), with what it names.
#[derive(Default)]
pub(super) struct Ids(HashMap<String, Target>);

impl Ids {
    /// What `id` names.
    pub(super) fn get(&self, id: &str) -> Option<&Target> {
        self.0.get(id)
    }
}

/// Messages that do not stop the load, shared by everything that reads a
/// document; each is one line naming its file and line.
pub(super) type Warnings = Rc<RefCell<Vec<String>>>;

/// A scene document read into elements.
pub(super) struct Document {
    /// The `<scene>` element (with included files spliced in).
    pub(super) root: Element,
    /// Every `id` and alias.
    pub(super) ids: Ids,
    /// Where files named by the scene are looked for, in order: the scene
    /// file's folder, then the `<path>`s (the last given first).
    pub(super) search_paths: Vec<PathBuf>,
    /// Warnings so far.
    pub(super) warnings: Warnings,
}

impl Document {
    /// The file `name` given at `at`: an absolute path as it is; a relative
    /// one in the first folder of the search path that has it, else in the
    /// folder of the file that names it, else (missing) in the scene's folder.
    pub(super) fn resolve(&self, name: &str, at: &Position) -> PathBuf {
        find_file(name, &self.search_paths, &at.dir)
    }
}

/// [`Document::resolve`] over `search_paths` and `dir`.
fn find_file(name: &str, search_paths: &[PathBuf], dir: &Path) -> PathBuf {
    let path = Path::new(name);
    if path.is_absolute() {
        return path.to_owned();
    }
    search_paths
        .iter()
        .map(|d| d.join(path))
        .chain(std::iter::once(dir.join(path)))
        .find(|p| p.is_file())
        .unwrap_or_else(|| {
            search_paths
                .first()
                .map_or(path.to_owned(), |d| d.join(path))
        })
}

/// Reads `text` (named `source` in messages, its files relative to
/// `base_dir`) with the `-D` `overrides`. `<default>`s are collected first,
/// so that a `$name` may precede its declaration; an override must be
/// declared or used.
pub(super) fn read(
    text: &str,
    source: &str,
    base_dir: &Path,
    overrides: &[(String, String)],
) -> Result<Document, LoadError> {
    let whole_file = |message: String| LoadError {
        location: source.into(),
        message,
    };
    let mut reader = Reader {
        params: overrides.iter().cloned().collect(),
        declared: HashSet::new(),
        used: HashSet::new(),
        substituted: 0,
        nodes: 0,
        offset: 0,
        search_paths: vec![base_dir.to_owned()],
        warnings: Warnings::default(),
        upgraded: false,
    };
    let file = FileContext {
        file: source.into(),
        dir: base_dir.into(),
        upgrade: false,
        include_depth: 0,
    };
    let root = reader
        .document(text, file, None)?
        .pop()
        .ok_or_else(|| whole_file("has no <scene>".into()))?;
    for (name, _) in overrides {
        if !reader.declared.contains(name) && !reader.used.contains(name) {
            return Err(whole_file(format!(
                "parameter \"{name}\" is given but neither declared by a <default> nor used"
            )));
        }
    }
    let ids = index_ids(&root)?;
    Ok(Document {
        root,
        ids,
        search_paths: reader.search_paths,
        warnings: reader.warnings,
    })
}

/// Every `id` below `root` and every `<alias>`, each checked once.
fn index_ids(root: &Element) -> Result<Ids, LoadError> {
    fn visit(element: &Element, top_level: Option<usize>, ids: &mut Ids) -> Result<(), LoadError> {
        if element.tag == "alias" {
            element.check_attributes(&["id", "as"])?;
            let (id, alias) = (element.require("id")?, element.require("as")?);
            let target = ids.get(id).cloned().ok_or_else(|| {
                element.at.error(format!(
                    "no object with id \"{id}\" is declared before this alias"
                ))
            })?;
            if ids.0.insert(alias.to_owned(), target).is_some() {
                return Err(element.at.error(format!("id \"{alias}\" is already used")));
            }
            return Ok(());
        }
        if PLUGIN_TAGS.contains(&element.tag.as_str())
            && let Some(id) = element.get("id")
        {
            let target = Target {
                tag: element.tag.clone(),
                top_level,
            };
            if let Some(previous) = ids.0.insert(id.to_owned(), target) {
                return Err(element.at.error(format!(
                    "id \"{id}\" is already used by a <{}>",
                    previous.tag
                )));
            }
        }
        for child in &element.children {
            visit(child, None, ids)?;
        }
        Ok(())
    }
    let mut ids = Ids::default();
    for (index, child) in root.children.iter().enumerate() {
        visit(child, Some(index), &mut ids)?;
    }
    Ok(ids)
}

/// The file an element comes from, and how to read it.
#[derive(Clone)]
struct FileContext {
    file: Rc<str>,
    dir: Rc<Path>,
    /// Whether the file is of a version before 2.0 (names are upgraded).
    upgrade: bool,
    /// How many `<include>`s deep the file is.
    include_depth: usize,
}

/// The state of reading a document (and the files it includes) into elements.
struct Reader {
    /// `$name` values: overrides, then defaults not overridden.
    params: HashMap<String, String>,
    /// Names declared by `<default>`.
    declared: HashSet<String>,
    /// The parameters some attribute referred to.
    used: HashSet<String>,
    /// Bytes inserted by `$name` substitution so far.
    substituted: usize,
    /// XML nodes read so far, in all files.
    nodes: usize,
    /// Bytes of the files read so far: orders elements across files.
    offset: usize,
    /// The scene's folder, then the `<path>`s.
    search_paths: Vec<PathBuf>,
    warnings: Warnings,
    /// Whether a file was upgraded from version 0.x (warned once).
    upgraded: bool,
}

impl Reader {
    fn position(&self, node: Node, file: &FileContext) -> Position {
        Position {
            file: file.file.clone(),
            dir: file.dir.clone(),
            line: node.document().text_pos_at(node.range().start).row,
            offset: self.offset + node.range().start,
            element: describe(node),
        }
    }

    /// The `<scene>` of `text` as one element for the main file (`depth`
    /// `None`); for a file included at `depth`, the children of its
    /// `<scene>`, or its root element if it is not a scene.
    fn document(
        &mut self,
        text: &str,
        file: FileContext,
        depth: Option<usize>,
    ) -> Result<Vec<Element>, LoadError> {
        let main = depth.is_none();
        let whole_file = |message: String| LoadError {
            location: file.file.to_string(),
            message,
        };
        let text = crate::input::strip_bom(text);
        if text.len() > MAX_FILE_BYTES {
            return Err(whole_file(super::too_large()));
        }
        let budget = (MAX_XML_NODES as usize).saturating_sub(self.nodes);
        let options = ParsingOptions {
            nodes_limit: u32::try_from(budget).unwrap_or(u32::MAX),
            ..ParsingOptions::default()
        };
        let doc = roxmltree::Document::parse_with_options(text, options).map_err(|e| match e {
            roxmltree::Error::NodesLimitReached => {
                whole_file(format!("has more than {MAX_XML_NODES} XML nodes"))
            }
            // roxmltree places these at 1:1; the file ends where it stops.
            roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
                LoadError {
                    location: format!("{}:{}", file.file, text.lines().count().max(1)),
                    message: format!("invalid XML: the file ends inside an element ({e})"),
                }
            }
            e => LoadError {
                location: format!("{}:{}", file.file, e.pos().row),
                message: format!("invalid XML: {e}"),
            },
        })?;
        self.nodes += doc.descendants().count();
        let root = doc.root_element();
        let at = self.position(root, &file);
        let is_scene = root.tag_name().name() == "scene" && root.tag_name().namespace().is_none();
        if main && !is_scene {
            return Err(at.error("the root element must be <scene>"));
        }
        let mut file = file;
        if is_scene {
            file.upgrade = self.version(root, &at)?;
        }
        self.collect_defaults(root, &file)?;
        let elements = match depth {
            None => vec![self.element(root, 0, &file)?],
            Some(depth) if is_scene => self.children(root, depth, &file)?,
            Some(depth) => vec![self.element(root, depth, &file)?],
        };
        self.offset += text.len() + 1;
        Ok(elements)
    }

    /// Checks the `<scene>`'s attributes and its `version` (0.4 to 3.x);
    /// returns whether the file's names need upgrading (before 2.0).
    fn version(&mut self, root: Node, at: &Position) -> Result<bool, LoadError> {
        if let Some(a) = root
            .attributes()
            .find(|a| !["version", "type", "id", "name"].contains(&a.name()))
        {
            return Err(at.error(format!(
                "unexpected attribute \"{}\" (allowed: version)",
                a.name()
            )));
        }
        let version = root
            .attribute("version")
            .ok_or_else(|| at.error("missing attribute \"version\""))?;
        let parts: Vec<Option<u32>> = version.split('.').map(|p| p.parse().ok()).collect();
        let (major, minor) = match parts[..] {
            [Some(major), Some(minor)] | [Some(major), Some(minor), Some(_)] => (major, minor),
            _ => (u32::MAX, 0),
        };
        match (major, minor) {
            (2 | 3, _) => Ok(false),
            (0, 4..) | (1, _) => {
                if !self.upgraded {
                    self.upgraded = true;
                    self.warnings.borrow_mut().push(at.warning(format!(
                        "version {version} upgraded as Mitsuba 3 does: camelCase names to \
                         snake_case, <lookAt>, ldrfilm, uoffset/uscale to to_uv"
                    )));
                }
                Ok(true)
            }
            _ => Err(at.error(format!(
                "version \"{}\" is not supported (Mitsuba 0.4 to 3.x)",
                shorten(version)
            ))),
        }
    }

    /// The `<default name value>` children of `root`, before anything is
    /// substituted; a name already given (an override, a default of an
    /// including file) keeps its value.
    fn collect_defaults(&mut self, root: Node, file: &FileContext) -> Result<(), LoadError> {
        let mut in_this_file = HashSet::new();
        for node in root.children().filter(|n| n.tag_name().name() == "default") {
            let at = self.position(node, file);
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
            if !in_this_file.insert(name) {
                return Err(at.error(format!("\"{name}\" is declared twice")));
            }
            self.declared.insert(name.to_owned());
            self.params
                .entry(name.to_owned())
                .or_insert_with(|| value.to_owned());
        }
        Ok(())
    }

    /// The element children of `node` (at `depth`), `<include>`s replaced by
    /// what they include and `<path>`s taken into the search path.
    fn children(
        &mut self,
        node: Node,
        depth: usize,
        file: &FileContext,
    ) -> Result<Vec<Element>, LoadError> {
        let mut children = Vec::new();
        for child in node.children().filter(Node::is_element) {
            match child.tag_name().name() {
                "include" if child.tag_name().namespace().is_none() => {
                    children.extend(self.include(child, depth, file)?);
                }
                "path" if child.tag_name().namespace().is_none() => {
                    let at = self.position(child, file);
                    if depth != 1 {
                        return Err(at.error("<path> must be a child of <scene>"));
                    }
                    self.path(child, &at, file)?;
                }
                _ => children.push(self.element(child, depth, file)?),
            }
        }
        Ok(children)
    }

    /// `<path value>`: a folder put first in the search path.
    fn path(&mut self, node: Node, at: &Position, file: &FileContext) -> Result<(), LoadError> {
        let value = self.attributes(node, at, &["value"])?;
        let value = value
            .into_iter()
            .find(|(k, _)| k == "value")
            .map(|(_, v)| v)
            .ok_or_else(|| at.error("missing attribute \"value\""))?;
        let dir = file.dir.join(&value);
        if !dir.is_dir() {
            return Err(at.error(format!("\"{}\" is not a folder", shorten(&value))));
        }
        self.search_paths.insert(1, dir);
        Ok(())
    }

    /// What `<include filename>` includes: the children of the file's
    /// `<scene>`, or its root element if it is not a scene.
    fn include(
        &mut self,
        node: Node,
        depth: usize,
        file: &FileContext,
    ) -> Result<Vec<Element>, LoadError> {
        let at = self.position(node, file);
        let attributes = self.attributes(node, &at, &["filename", "name"])?;
        let name = attributes
            .into_iter()
            .find(|(k, _)| k == "filename")
            .map(|(_, v)| v)
            .ok_or_else(|| at.error("missing attribute \"filename\""))?;
        if file.include_depth >= MAX_INCLUDE_DEPTH {
            return Err(at.error(format!(
                "includes are nested more than {MAX_INCLUDE_DEPTH} deep"
            )));
        }
        // The including file's folder first, then the search path.
        let dirs: Vec<PathBuf> = std::iter::once(file.dir.to_path_buf())
            .chain(self.search_paths.iter().cloned())
            .collect();
        let path = find_file(&name, &dirs, &file.dir);
        let bytes = crate::input::read_bytes(&path, MAX_FILE_BYTES as u64)
            .map_err(|e| at.error(format!("cannot read {}: {e}", path.display())))?;
        let text = String::from_utf8(bytes)
            .map_err(|_| at.error(format!("{} is not UTF-8 text", path.display())))?;
        let included = FileContext {
            file: path.display().to_string().into(),
            dir: path.parent().unwrap_or(Path::new("")).into(),
            upgrade: false,
            include_depth: file.include_depth + 1,
        };
        self.document(&text, included, Some(depth))
    }

    /// The attributes of `node`, each one of `allowed`, `$`-substituted.
    fn attributes(
        &mut self,
        node: Node,
        at: &Position,
        allowed: &[&str],
    ) -> Result<Vec<(String, String)>, LoadError> {
        node.attributes()
            .map(|a| {
                if a.namespace().is_some() || !allowed.contains(&a.name()) {
                    return Err(at.error(format!(
                        "unexpected attribute \"{}\" (allowed: {})",
                        a.name(),
                        allowed.join(", ")
                    )));
                }
                Ok((a.name().to_owned(), self.substitute(at, a.value())?))
            })
            .collect()
    }

    /// `node`, `depth` levels below the root, and everything inside it; text
    /// other than whitespace is an error, and so are elements of another XML
    /// namespace and plugins nested deeper than [`MAX_NESTING`] (before
    /// anything deeper is read: the depth of the recursion is bounded).
    fn element(
        &mut self,
        node: Node,
        depth: usize,
        file: &FileContext,
    ) -> Result<Element, LoadError> {
        let at = self.position(node, file);
        if let Some(namespace) = node.tag_name().namespace() {
            return Err(at.error(format!(
                "an element of the XML namespace \"{}\" (Mitsuba's have none)",
                shorten(namespace)
            )));
        }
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
        if let Some(a) = node.attributes().find(|a| a.namespace().is_some()) {
            return Err(at.error(format!(
                "an attribute \"{}\" of another XML namespace",
                a.name()
            )));
        }
        let attributes = if tag == "default" {
            node.attributes()
                .map(|a| (a.name().to_owned(), a.value().to_owned()))
                .collect()
        } else {
            node.attributes()
                .map(|a| Ok((a.name().to_owned(), self.substitute(&at, a.value())?)))
                .collect::<Result<_, LoadError>>()?
        };
        let children = self.children(node, depth + 1, file)?;
        let mut element = Element {
            tag: tag.to_owned(),
            attributes,
            children,
            at,
        };
        if file.upgrade {
            upgrade::element(&mut element);
        }
        Ok(element)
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
    /// `<rgb>` or `<srgb>`, linear.
    Color(Vec3),
    /// `<spectrum>` or `<blackbody>`, converted when a plugin says what it is for.
    Spectrum(Spectrum),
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

/// One finite number in f64 (spectra are converted in double precision).
fn number_f64(at: &Position, text: &str) -> Result<f64, LoadError> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(at.error(format!(
            "cannot parse \"{}\" as a finite number",
            shorten(text)
        ))),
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

/// An `<srgb>` value: `#rrggbb` or 1 or 3 numbers in [0, 1], sRGB-encoded.
fn srgb(at: &Position, text: &str) -> Result<Vec3, LoadError> {
    let encoded = match text.trim().strip_prefix('#') {
        Some(hex) if hex.len() == 6 && hex.is_ascii() => {
            let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16);
            match (byte(0), byte(2), byte(4)) {
                (Ok(r), Ok(g), Ok(b)) => Vec3::new(r.into(), g.into(), b.into()) / 255.0,
                _ => return Err(at.error(format!("\"{}\" is not #rrggbb", shorten(text)))),
            }
        }
        Some(_) => return Err(at.error(format!("\"{}\" is not #rrggbb", shorten(text)))),
        None => vec3(at, text, true)?,
    };
    Ok(spectrum::srgb_to_linear(encoded))
}

/// A `<spectrum value>`: `λ:v, …` pairs, or one number for all wavelengths.
fn spectrum_value(at: &Position, text: &str) -> Result<Spectrum, LoadError> {
    if !text.contains(':') {
        return match numbers(at, text)?[..] {
            [v] => Ok(Spectrum::Uniform(v.into())),
            _ => Err(at.error("a spectrum is one number or \"wavelength:value\" pairs")),
        };
    }
    let points = text
        .split(',')
        .map(|pair| match pair.split_once(':') {
            Some((w, v)) => Ok((number_f64(at, w)?, number_f64(at, v)?)),
            None => Err(at.error(format!(
                "\"{}\" is not a \"wavelength:value\" pair",
                shorten(pair.trim())
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    spectrum::check_points(&points).map_err(|m| at.error(m))?;
    Ok(Spectrum::Sampled(points))
}

/// A black body: Mitsuba 3's `<spectrum type="blackbody">` with a nested
/// `temperature`, or 0.6's `<blackbody temperature="5000K" scale>`.
fn blackbody(element: &Element) -> Result<Spectrum, LoadError> {
    let at = &element.at;
    let (temperature, scale) = if element.tag == "blackbody" {
        element.check_attributes(&["name", "temperature", "scale"])?;
        element.no_children()?;
        let text = element.require("temperature")?;
        let kelvin = text.trim().strip_suffix(['K', 'k']).unwrap_or(text);
        let scale = element
            .get("scale")
            .map_or(Ok(1.0), |s| number_f64(at, s))?;
        (number_f64(at, kelvin)?, scale)
    } else {
        element.check_attributes(&["name", "type"])?;
        let mut temperature = None;
        for child in &element.children {
            child.check_attributes(&["name", "value"])?;
            match (child.tag.as_str(), child.require("name")?) {
                ("float", "temperature") => {
                    temperature = Some(number_f64(&child.at, child.require("value")?)?);
                }
                _ => {
                    return Err(child
                        .at
                        .error("a blackbody spectrum takes <float name=\"temperature\"> only"));
                }
            }
        }
        let temperature =
            temperature.ok_or_else(|| at.error("needs <float name=\"temperature\">"))?;
        (temperature, 1.0)
    };
    if temperature <= 0.0 {
        return Err(at.error(format!("temperature {temperature} K is not positive")));
    }
    Ok(Spectrum::Blackbody { temperature, scale })
}

/// A parameter element (`<float>`, `<rgb>`, `<transform>`, …); files it
/// names (a spectrum's `.spd`) are found through `document`.
fn property(element: &Element, document: &Document) -> Result<Prop, LoadError> {
    let tag = element.tag.as_str();
    let at = &element.at;
    let blackbody_object = tag == "spectrum" && element.get("type").is_some();
    match tag {
        "point" | "vector" => element.check_attributes(&["name", "value", "x", "y", "z"])?,
        "transform" => element.check_attributes(&["name"])?,
        // Mitsuba 0.6's colour intent means nothing in RGB.
        "rgb" => element.check_attributes(&["name", "value", "intent"])?,
        "spectrum" if !blackbody_object => {
            element.check_attributes(&["name", "value", "filename", "intent"])?;
        }
        "spectrum" | "blackbody" => {}
        _ => element.check_attributes(&["name", "value"])?,
    }
    let name = element.require("name")?.to_owned();
    if !["transform", "spectrum"].contains(&tag) {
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
        "srgb" => Value::Color(srgb(at, value()?)?),
        "spectrum" if blackbody_object => match element.require("type")? {
            "blackbody" => Value::Spectrum(blackbody(element)?),
            other => {
                return Err(at.error(format!(
                    "spectrum type \"{}\" is not supported (blackbody)",
                    shorten(other)
                )));
            }
        },
        "blackbody" => Value::Spectrum(blackbody(element)?),
        "spectrum" => {
            element.no_children()?;
            match (element.get("value"), element.get("filename")) {
                (Some(text), None) => Value::Spectrum(spectrum_value(at, text)?),
                (None, Some(file)) => {
                    let path = document.resolve(file, at);
                    let text = crate::input::read_text(&path, crate::input::MAX_SMALL_FILE_BYTES)
                        .map_err(|e| {
                        at.error(format!("cannot read {}: {e}", path.display()))
                    })?;
                    let points = spectrum::parse_spd(crate::input::strip_bom(&text)).map_err(
                        |(line, message)| LoadError {
                            location: format!("{}:{line}", path.display()),
                            message,
                        },
                    )?;
                    spectrum::check_points(&points)
                        .map_err(|m| at.error(format!("{}: {m}", path.display())))?;
                    Value::Spectrum(Spectrum::Sampled(points))
                }
                _ => return Err(at.error("needs either \"value\" or \"filename\"")),
            }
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
    /// `<ref id>` children, with the tag of what they name.
    refs: Vec<Ref>,
    pub(super) at: Position,
    warnings: Warnings,
}

/// A `<ref id>` child.
struct Ref {
    id: String,
    /// The tag of the element `id` names.
    tag: String,
    at: Position,
}

/// A nested plugin given inline or as a reference to another one.
pub(super) enum Child {
    Inline(Plugin),
    Ref(String, Position),
}

impl Plugin {
    /// `element` and everything inside it; its references must name ids of
    /// `document`.
    pub(super) fn read(element: &Element, document: &Document) -> Result<Self, LoadError> {
        let at = &element.at;
        element.check_attributes(&["type", "id", "name"])?;
        let ty = element.require("type")?.to_owned();
        let mut plugin = Plugin {
            tag: element.tag.clone(),
            ty,
            id: element.get("id").map(str::to_owned),
            props: Vec::new(),
            nested: Vec::new(),
            refs: Vec::new(),
            at: at.clone(),
            warnings: document.warnings.clone(),
        };
        for child in &element.children {
            match child.tag.as_str() {
                "spectrum" if child.get("type").is_some() && child.get("name").is_none() => {
                    return Err(child.at.error("a spectrum plugin needs a \"name\""));
                }
                tag if PROPERTY_TAGS.contains(&tag) => {
                    let prop = property(child, document)?;
                    if plugin.props.iter().any(|p| p.name == prop.name) {
                        return Err(child
                            .at
                            .error(format!("a second value for \"{}\"", prop.name)));
                    }
                    plugin.props.push(prop);
                }
                tag if PLUGIN_TAGS.contains(&tag) => {
                    plugin.nested.push(Plugin::read(child, document)?);
                }
                "ref" => {
                    child.check_attributes(&["id", "name"])?;
                    child.no_children()?;
                    let id = child.require("id")?;
                    let target = document.ids.get(id).ok_or_else(|| {
                        child
                            .at
                            .error(format!("no object with id \"{}\" is declared", shorten(id)))
                    })?;
                    plugin.refs.push(Ref {
                        id: id.to_owned(),
                        tag: target.tag.clone(),
                        at: child.at.clone(),
                    });
                }
                "alias" => {}
                tag => return Err(child.at.error(format!("unknown element <{tag}>"))),
            }
        }
        Ok(plugin)
    }

    /// Records a warning about this plugin.
    pub(super) fn warn(&self, message: impl std::fmt::Display) {
        self.warnings.borrow_mut().push(self.at.warning(message));
    }

    /// Removes the parameter `name`, of any type, if it is given: for
    /// parameters that are accepted and have no effect.
    pub(super) fn discard(&mut self, name: &str) {
        self.take(name);
    }

    /// Whether the parameter `name` is given.
    pub(super) fn has(&self, name: &str) -> bool {
        self.props.iter().any(|p| p.name == name)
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

    /// A reflectance-like colour: `<rgb>`, `<srgb>`, a `<float>` grey or a
    /// `<spectrum>` (under D65, clamped to [0, 1] with a warning, as
    /// Mitsuba's RGB variants convert it).
    pub(super) fn color(&mut self, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.colour_as(name, Intent::Reflectance)
    }

    /// An emitted colour (radiance, intensity, irradiance): as
    /// [`Plugin::color`], but a spectrum is taken as it is (no illuminant),
    /// and a uniform spectrum has the colour of a flat spectrum in sRGB.
    pub(super) fn emission(&mut self, name: &str) -> Result<Option<Vec3>, LoadError> {
        self.colour_as(name, Intent::Emission)
    }

    fn colour_as(&mut self, name: &str, intent: Intent) -> Result<Option<Vec3>, LoadError> {
        let at = self
            .props
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.at.clone());
        let value = self.typed(name, "an <rgb>, <spectrum> or <float>", |v| match v {
            Value::Color(c) => Some(Ok(c)),
            Value::Float(x) => Some(Ok(Vec3::splat(x))),
            Value::Spectrum(s) => Some(Err(s)),
            _ => None,
        })?;
        let (Some(value), Some(at)) = (value, at) else {
            return Ok(None);
        };
        match value {
            Ok(c) => Ok(Some(c)),
            Err(spectrum) => match spectrum.to_rgb(intent) {
                Some((rgb, clamped)) => {
                    if clamped {
                        self.warnings.borrow_mut().push(at.warning(format!(
                            "the spectrum's colour is out of gamut: clamped to {rgb}"
                        )));
                    }
                    Ok(Some(rgb))
                }
                None => Err(at.error(format!("\"{name}\" cannot be a black body"))),
            },
        }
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

    /// Takes the nested `<tag>` plugin or the `<ref>` to one; a second one
    /// is an error.
    pub(super) fn child(&mut self, tag: &str) -> Result<Option<Child>, LoadError> {
        let inline = self.plugin(tag)?;
        let refs: Vec<Ref> = self.refs.extract_if(.., |r| r.tag == tag).collect();
        let second = match (&inline, &refs[..]) {
            (Some(_), [r, ..]) | (None, [_, r, ..]) => Some(&r.at),
            _ => None,
        };
        if let Some(at) = second {
            return Err(at.error(format!("a second <{tag}> (one is allowed here)")));
        }
        Ok(inline
            .map(Child::Inline)
            .or_else(|| refs.into_iter().next().map(|r| Child::Ref(r.id, r.at))))
    }

    /// Takes every nested `<tag>` plugin and `<ref>` to one, in file order.
    pub(super) fn children_of(&mut self, tag: &str) -> Vec<Child> {
        let mut found: Vec<(usize, Child)> = self
            .nested
            .extract_if(.., |n| n.tag == tag)
            .map(|p| (p.at.offset, Child::Inline(p)))
            .chain(
                self.refs
                    .extract_if(.., |r| r.tag == tag)
                    .map(|r| (r.at.offset, Child::Ref(r.id, r.at))),
            )
            .collect();
        found.sort_by_key(|(offset, _)| *offset);
        found.into_iter().map(|(_, child)| child).collect()
    }

    /// Checks that every parameter and nested element was used.
    pub(super) fn finish(&self) -> Result<(), LoadError> {
        let what = format!("<{} type=\"{}\">", self.tag, self.ty);
        if let Some(prop) = self.props.iter().min_by_key(|p| p.at.offset) {
            return Err(prop
                .at
                .error(format!("{what} takes no parameter \"{}\"", prop.name)));
        }
        let nested = self.nested.iter().map(|n| {
            (
                n.at.offset,
                n.at.error(format!("cannot be nested in {what}")),
            )
        });
        let refs = self.refs.iter().map(|r| {
            let message = format!(
                "\"{}\" is a <{}>, which cannot be nested in {what}",
                r.id, r.tag
            );
            (r.at.offset, r.at.error(message))
        });
        if let Some((_, error)) = nested.chain(refs).min_by_key(|(offset, _)| *offset) {
            return Err(error);
        }
        Ok(())
    }
}
