//! The scene as loaded from a file: plain data, independent of any loader.
//!
//! Every loader (Mitsuba XML, OBJ/MTL, the built-in Cornell box) produces a
//! [`SceneDescription`]; [`crate::world::World::build`] turns it into the
//! render-time scene (world-space primitives, BVH, lights). All geometry here
//! is in world space unless a field says otherwise.

use glam::{Mat4, Vec3};
use sampling::SamplerKind;

use crate::bsdf::Material;
use crate::light::Light;
use crate::shape::{Shape, TriangleMesh};

/// Linear RGB (Rec. 709 primaries).
pub type Rgb = Vec3;

/// The luminance Y of linear Rec. 709 RGB (Mitsuba's weights): what a scalar
/// importance of a colour weighs. Every weight is positive, so Y = 0 only
/// for black.
#[inline]
pub fn luminance(c: Rgb) -> f32 {
    0.212_671 * c.x + 0.715_160 * c.y + 0.072_169 * c.z
}

/// Everything a render needs, as the user described it.
#[derive(Clone, Debug)]
pub struct SceneDescription {
    /// Where the scene came from (a path, or "built-in Cornell box"), for messages.
    pub source: String,
    /// The camera.
    pub camera: CameraDescription,
    /// Film size and reconstruction filter.
    pub film: FilmDescription,
    /// Samples per pixel asked for by the scene.
    pub spp: u32,
    /// The sampler asked for by the scene (Mitsuba's `<sampler type>`, mapped).
    pub sampler: SamplerKind,
    /// Integrator and its parameters.
    pub integrator: IntegratorDescription,
    /// Materials, referenced by index from [`ShapeDescription::material`].
    pub materials: Vec<MaterialDescription>,
    /// Surfaces, each possibly an area emitter.
    pub shapes: Vec<ShapeDescription>,
    /// Emitters that are not attached to a shape: point lights and lights
    /// at infinity (area lights are [`ShapeDescription::emission`]).
    pub emitters: Vec<Light>,
    /// What the loader accepted but had to say (an upgraded file version,
    /// ignored options, a colour clamped into gamut, …): one line each,
    /// naming the file and line or element. They do not change the image.
    pub warnings: Vec<String>,
}

/// Which image axis the field of view is measured along (Mitsuba's `fov_axis`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// The shorter image side.
    Smaller,
    /// The longer image side.
    Larger,
    /// The image diagonal.
    Diagonal,
}

/// How a camera maps the film to rays (Mitsuba's sensor plugins).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// A pinhole (`perspective`), the image centre shifted by
    /// `principal_point` (Mitsuba's `principal_point_offset_x/y`, in units
    /// of the film's width and height).
    Perspective {
        /// The shift of the image centre.
        principal_point: glam::Vec2,
    },
    /// A thin lens (`thinlens`): rays from a disk of `aperture_radius`
    /// through the point of the pinhole ray at `focus_distance` along the
    /// view axis.
    ThinLens {
        /// The lens radius.
        aperture_radius: f32,
        /// Distance of the plane in focus, along the view axis.
        focus_distance: f32,
    },
    /// Parallel rays along +z (`orthographic`) from the rectangle
    /// [−1, 1] × [−1/aspect, 1/aspect] of the near plane, through
    /// `to_world` (whose scale sets the rectangle's size).
    Orthographic,
}

impl Projection {
    /// A centred pinhole.
    pub const PINHOLE: Self = Self::Perspective {
        principal_point: glam::Vec2::ZERO,
    };
}

/// A camera with Mitsuba 3's sensor conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraDescription {
    /// Camera-to-world transform; columns are (−right, up, forward, origin)
    /// for a look-at, as in Mitsuba (camera space looks down +z, +x left).
    pub to_world: Mat4,
    /// Full field of view in degrees along `fov_axis`.
    pub fov_degrees: f32,
    /// The axis `fov_degrees` is measured along.
    pub fov_axis: FovAxis,
    /// Rays start at this distance along the view axis.
    pub near_clip: f32,
    /// Rays end at this distance along the view axis.
    pub far_clip: f32,
    /// Pinhole, thin lens or orthographic.
    pub projection: Projection,
}

/// Pixel reconstruction filter, with Mitsuba's parameters: a pixel is the
/// filter-weighted mean of the radiance around its centre (x in pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterDescription {
    /// Each sample counts only in its own pixel (the pixel value is the mean).
    Box,
    /// max(0, 1 − |x| / radius).
    Tent {
        /// Radius in pixels (Mitsuba's default 1).
        radius: f32,
    },
    /// exp(−x²/2σ²) − exp(−r²/2σ²), clamped at 0, with r = 4σ.
    Gaussian {
        /// Standard deviation in pixels (Mitsuba's default 0.5).
        stddev: f32,
    },
    /// The Mitchell–Netravali cubic of radius 2 (Catmull-Rom: B = 0, C = ½).
    Mitchell {
        /// Mitsuba's `B` (1/3).
        b: f32,
        /// Mitsuba's `C` (1/3).
        c: f32,
    },
    /// sinc(x) · sinc(x / lobes) on |x| < lobes.
    Lanczos {
        /// Lobes on each side, the radius in pixels (Mitsuba's default 3).
        lobes: u32,
    },
}

/// The part of the film that is rendered (Mitsuba's `crop_*`): pixels
/// `[x, x + width) × [y, y + height)` of the full film, which the camera
/// still spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CropWindow {
    /// First column.
    pub x: u32,
    /// First row.
    pub y: u32,
    /// Columns rendered (the output image's width).
    pub width: u32,
    /// Rows rendered (the output image's height).
    pub height: u32,
}

/// Film resolution and filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmDescription {
    /// Width in pixels, 1..=65536, of the full film the camera spans.
    pub width: u32,
    /// Height in pixels, 1..=65536.
    pub height: u32,
    /// Reconstruction filter.
    pub filter: FilterDescription,
    /// The rendered part, if not the whole film.
    pub crop: Option<CropWindow>,
    /// Whether samples are also taken in a border outside the rendered part
    /// (Mitsuba's `sample_border`), so that its edge pixels are filtered like
    /// the others; without it their filter is cut at the edge.
    pub sample_border: bool,
}

impl FilmDescription {
    /// A `width` × `height` film, uncropped, without a border.
    pub fn new(width: u32, height: u32, filter: FilterDescription) -> Self {
        Self {
            width,
            height,
            filter,
            crop: None,
            sample_border: false,
        }
    }

    /// The rendered part: the crop window or the whole film.
    pub fn window(&self) -> CropWindow {
        self.crop.unwrap_or(CropWindow {
            x: 0,
            y: 0,
            width: self.width,
            height: self.height,
        })
    }

    /// Width and height of the image rendered (the crop window's).
    pub fn image_size(&self) -> (u32, u32) {
        let window = self.window();
        (window.width, window.height)
    }
}

/// The integrators a scene file can ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Direct lighting (Mitsuba's `direct`).
    Direct,
    /// Path tracing (Mitsuba's `path`).
    Path,
    /// Debug: surface albedo at the first hit.
    Albedo,
    /// Debug: shading normal at the first hit, mapped to `n · 0.5 + 0.5`.
    Normals,
    /// Ambient occlusion at the first hit.
    Ao,
}

impl IntegratorKind {
    /// Every integrator.
    pub const ALL: [Self; 5] = [
        Self::Path,
        Self::Direct,
        Self::Albedo,
        Self::Normals,
        Self::Ao,
    ];

    /// The name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Direct => "direct",
            Self::Path => "path",
            Self::Albedo => "albedo",
            Self::Normals => "normals",
            Self::Ao => "ao",
        }
    }

    /// What it computes, in a few words (command-line help).
    pub fn summary(self) -> &'static str {
        match self {
            Self::Direct => "Direct lighting with a selectable estimator (`--strategy`)",
            Self::Path => "Path tracing with NEE and MIS",
            Self::Albedo => "Debug: albedo at the first hit",
            Self::Normals => "Debug: shading normals",
            Self::Ao => "Ambient occlusion (`--ao-sampling`, `--ao-distance`, `--ao-samples`)",
        }
    }

    /// The integrator called `name`, or an error listing the valid names.
    pub fn parse(name: &str) -> Result<Self, String> {
        sampling::names::parse_name(&Self::ALL, name, Self::name, "integrator")
    }
}

/// The integrator with the parameters Mitsuba's plugins take.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorDescription {
    /// Which integrator.
    pub kind: IntegratorKind,
    /// Path segments (Mitsuba's `max_depth`): −1 unbounded, 1 emitters only, 2 direct.
    pub max_depth: i32,
    /// Depth from which Russian roulette starts (Mitsuba's `rr_depth`).
    pub rr_depth: u32,
    /// Light samples per shading point (`direct`'s `emitter_samples`).
    pub emitter_samples: u32,
    /// BSDF samples per shading point (`direct`'s `bsdf_samples`).
    pub bsdf_samples: u32,
    /// mcrender's own `strategy` parameter, if given (for `ao`: its
    /// direction sampling, `uniform-hemisphere`, `theta-phi` or `cosine`).
    pub strategy: Option<String>,
    /// Directions per shading point of `ao` (Mitsuba 0.6's `shadingSamples`).
    pub ao_samples: u32,
    /// How far `ao` looks for occluders (Mitsuba 0.6's `rayLength`; ∞: any distance).
    pub ao_distance: f32,
    /// Whether emitters seen directly by the camera are hidden.
    pub hide_emitters: bool,
}

impl Default for IntegratorDescription {
    /// Mitsuba's `path` defaults: unbounded depth, roulette from depth 5.
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Path,
            max_depth: -1,
            rr_depth: 5,
            emitter_samples: 1,
            bsdf_samples: 1,
            strategy: None,
            ao_samples: 1,
            ao_distance: f32::INFINITY,
            hide_emitters: false,
        }
    }
}

/// A named material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDescription {
    /// The id it had in the file (or a generated name), for messages and `info`.
    pub name: String,
    /// Its BSDF on each side.
    pub material: Material,
}

/// The geometry of a shape of the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A triangle mesh (OBJ, PLY, or a tessellated cube).
    Mesh(TriangleMesh),
    /// One analytic shape: Mitsuba's `rectangle` (a parallelogram through
    /// `to_world`), `sphere` or `disk`.
    Shape(Shape),
}

/// One surface of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeDescription {
    /// The id it had in the file (or a generated name), for messages and `info`.
    pub name: String,
    /// Its geometry, world space.
    pub geometry: Geometry,
    /// Index into [`SceneDescription::materials`].
    pub material: usize,
    /// Radiance emitted from the front face, if it is an area emitter.
    pub emission: Option<Rgb>,
    /// Whether the front face is flipped (Mitsuba's `flip_normals`).
    pub flip_normals: bool,
}
