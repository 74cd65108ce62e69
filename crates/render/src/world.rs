//! The render-time scene: world-space primitives in one BVH, materials,
//! lights with the discrete distribution that picks among them, the camera.
//! Built once from a [`SceneDescription`]; read-only (and `Sync`) while rendering.

use glam::{Vec2, Vec3};
use sampling::distribution::DiscreteDistribution;
use sampling::pdf::{Discrete, Pdf};

pub use crate::accel::Coherence;
use crate::accel::{Accel, AccelError, AccelKind};
use crate::bsdf::Material;
use crate::camera::Camera;
use crate::film::filter::PixelFilter;
use crate::geometry::{self, Ray, SpawnOrigins};
use crate::light::{AreaLight, Light, LightBvh, LightContext, LightPoint};
use crate::scene::{Geometry, LoadError, Rgb, SceneDescription};
use crate::shape::Shape;

/// The discrete distributions that pick a light for a light sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightPick {
    /// Every light equally likely.
    Uniform = 0,
    /// ∝ emitted power (mean over channels).
    Power = 1,
    /// ∝ surface area; lights without area (point, environment) get the mean
    /// area of the area lights (or 1), so that none is left unsampled.
    Area = 2,
    /// ∝ an estimate of what each light brings to the shading point, by a
    /// walk down the light BVH ([`LightBvh`]); lights at infinity beside it.
    Bvh = 3,
}

impl LightPick {
    /// Every distribution, in index order.
    pub const ALL: [Self; 4] = [Self::Uniform, Self::Power, Self::Area, Self::Bvh];
    /// The distributions fixed for the scene (the same at every point), in
    /// index order.
    const FIXED: [Self; 3] = [Self::Uniform, Self::Power, Self::Area];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::Power => "power",
            Self::Area => "area",
            Self::Bvh => "bvh",
        }
    }

    /// The unnormalised weight of each light, for the fixed distributions.
    fn weights(self, lights: &[Light]) -> Vec<f32> {
        match self {
            Self::Uniform | Self::Bvh => vec![1.0; lights.len()],
            Self::Power => {
                let powers: Vec<f32> = lights
                    .iter()
                    .map(|l| l.power().element_sum() / 3.0)
                    .collect();
                // All black: any pick is as good (each gives nothing).
                if powers.iter().all(|&p| p == 0.0) {
                    Self::Uniform.weights(lights)
                } else {
                    powers
                }
            }
            Self::Area => {
                let areas: Vec<Option<f32>> = lights.iter().map(Light::area).collect();
                let (sum, count) = areas
                    .iter()
                    .flatten()
                    .fold((0.0, 0), |(s, c), a| (s + a, c + 1));
                let mean = if count > 0 { sum / count as f32 } else { 1.0 };
                areas.into_iter().map(|a| a.unwrap_or(mean)).collect()
            }
        }
    }
}

/// What a primitive belongs to.
#[derive(Clone, Copy, Debug)]
struct PrimitiveInfo {
    material: u32,
    /// Index into the lights, if the primitive's shape emits.
    light: Option<u32>,
    /// The factor of the geometric normal: −1 where the shape's front face
    /// is flipped, else 1 (one exact product per hit, where a conditional
    /// negation compiled to a vector select).
    facing: f32,
    /// Index of the first of three vertex normals in `vertex_normals`, if any.
    normals: Option<u32>,
}

/// Emission a ray sees, if nothing lies in front ([`World::emission_along`]).
#[derive(Clone, Copy, Debug)]
pub struct SeenEmission {
    /// The radiance arriving along the ray.
    pub radiance: Rgb,
    /// The light it comes from.
    pub light: usize,
    /// Where the ray meets the light; `None` for the environment.
    pub point: Option<LightPoint>,
    /// The distance to the light along the (unit) direction; ∞ for the
    /// environment.
    pub distance: f32,
}

/// A ray–surface intersection, everything shading needs.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// World position.
    pub position: Vec3,
    /// Unit geometric normal on the surface's front side.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated where the mesh has normals), on the
    /// same side as `geometric_normal`.
    pub shading_normal: Vec3,
    /// The surface's texture coordinates there.
    pub uv: Vec2,
    /// The index of the light this surface is, if it emits (32 bits, as the
    /// primitive's: a smaller hit to copy through the queues).
    pub light: Option<u32>,
    material: u32,
}

impl SurfaceHit {
    /// The origins of rays leaving this surface point, each side's offset
    /// computed once ([`SpawnOrigins`]).
    #[inline]
    pub fn spawn_origins(&self) -> SpawnOrigins {
        SpawnOrigins::new(self.position, self.geometric_normal)
    }

    /// Where light is sampled from at the hit: its position and shading
    /// normal.
    #[inline]
    pub fn light_context(&self) -> LightContext {
        LightContext {
            position: self.position,
            normal: self.shading_normal,
        }
    }

    /// The hit as a point of the light it is on.
    #[inline]
    pub fn light_point(&self) -> LightPoint {
        LightPoint {
            position: self.position,
            normal: self.geometric_normal,
        }
    }
}

/// How rays that can only count emission find the emitter they meet.
enum Emitters {
    /// The scene has no emitting primitives.
    None,
    /// A BVH over the emitting primitives, and the index in the scene's list
    /// of each of them: for scenes where they are a small part.
    Own {
        accel: Box<Accel>,
        primitives: Vec<u32>,
    },
    /// Most primitives emit: the closest hit of the whole scene, which an own
    /// BVH would all but repeat.
    WholeScene,
}

impl Emitters {
    /// The search for the emitters among `primitives` (those whose `info`
    /// names a light).
    fn build(primitives: &[Shape], info: &[PrimitiveInfo]) -> Result<Self, AccelError> {
        let indices: Vec<u32> = (0..primitives.len() as u32)
            .filter(|&i| info[i as usize].light.is_some())
            .collect();
        if indices.is_empty() {
            return Ok(Self::None);
        }
        if indices.len() > primitives.len() / 2 {
            return Ok(Self::WholeScene);
        }
        let emitting = indices.iter().map(|&i| primitives[i as usize]).collect();
        Ok(Self::Own {
            // Small, and traced one ray at a time: the pure-Rust BVH.
            accel: Box::new(Accel::build(emitting, AccelKind::Bvh8)?),
            primitives: indices,
        })
    }
}

/// The scene prepared for rendering.
pub struct World {
    accel: Accel,
    /// For rays that can only count emission.
    emitters: Emitters,
    info: Vec<PrimitiveInfo>,
    vertex_normals: Vec<Vec3>,
    materials: Vec<Material>,
    lights: Vec<Light>,
    /// One distribution per fixed [`LightPick`], in `LightPick::FIXED` order.
    light_picks: [Option<DiscreteDistribution>; 3],
    /// The tree of [`LightPick::Bvh`] (`None` without lights).
    light_bvh: Option<LightBvh>,
    environment: Option<usize>,
    /// The camera for the description's film size.
    pub camera: Camera,
    /// Where each pixel's samples go on the film (the reconstruction filter
    /// over the rendered window).
    pub pixel_filter: PixelFilter,
}

impl World {
    /// Build the BVH (the build's default backend, [`AccelKind::default`]),
    /// the materials and the lights of `scene`. Lights are picked for
    /// next-event estimation in proportion to their power.
    pub fn build(scene: &SceneDescription) -> Result<Self, LoadError> {
        Self::build_with(scene, AccelKind::default())
    }

    /// [`World::build`] with the `accel` backend.
    pub fn build_with(scene: &SceneDescription, accel: AccelKind) -> Result<Self, LoadError> {
        let materials: Vec<Material> = scene.materials.iter().map(|m| m.material).collect();
        let mut primitives = Vec::new();
        let mut info = Vec::new();
        let mut vertex_normals = Vec::new();
        let mut lights = Vec::new();
        for shape in &scene.shapes {
            let material = u32::try_from(shape.material)
                .ok()
                .filter(|&m| (m as usize) < materials.len())
                .ok_or_else(|| {
                    LoadError::element(&scene.source, &shape.name, "material index out of range")
                })?;
            // The light `emitter` is, if the shape emits.
            let mut light = |emitter: Shape| {
                shape.emission.map(|radiance| {
                    lights.push(Light::Area(AreaLight::new(
                        emitter,
                        radiance,
                        shape.flip_normals,
                    )));
                    (lights.len() - 1) as u32
                })
            };
            let mut add = |primitive: Shape, normals: Option<u32>, light: Option<u32>| {
                primitives.push(primitive);
                info.push(PrimitiveInfo {
                    material,
                    light,
                    facing: if shape.flip_normals { -1.0 } else { 1.0 },
                    normals,
                });
            };
            match &shape.geometry {
                Geometry::Mesh(mesh) => {
                    // A lamp exported as a quad: one parallelogram light
                    // over both triangles, which are traced as the file has them.
                    let quad = shape
                        .emission
                        .and(mesh.as_parallelogram())
                        .map(|quad| light(Shape::Parallelogram(quad)));
                    for face in 0..mesh.indices.len() {
                        let triangle = Shape::Triangle(mesh.triangle(face));
                        let normals = mesh.vertex_normals(face).map(|n| {
                            vertex_normals.extend(n);
                            (vertex_normals.len() - 3) as u32
                        });
                        let light = quad.unwrap_or_else(|| light(triangle));
                        add(triangle, normals, light);
                    }
                }
                // Traced as its two triangles, sampled as one light.
                &Geometry::Shape(emitter @ Shape::Parallelogram(parallelogram)) => {
                    let light = light(emitter);
                    for triangle in parallelogram.triangles() {
                        add(Shape::Triangle(triangle), None, light);
                    }
                }
                &Geometry::Shape(shape) => add(shape, None, light(shape)),
            }
        }
        let mut environment = None;
        for emitter in &scene.emitters {
            if emitter.is_infinite() {
                // Mitsuba's rule too: the escaped ray's radiance is one light's.
                if let Some(first) = environment {
                    let first: &Light = &lights[first];
                    return Err(LoadError::element(
                        &scene.source,
                        emitter.kind_name(),
                        format!(
                            "a scene has at most one light at infinity, and it already has a {}",
                            first.kind_name()
                        ),
                    ));
                }
                environment = Some(lights.len());
            }
            lights.push(emitter.clone());
        }
        let light_picks = LightPick::FIXED.map(|pick| {
            let weights = pick.weights(&lights);
            if lights.is_empty() {
                return Ok(None);
            }
            DiscreteDistribution::new(&weights).map(Some).map_err(|e| {
                LoadError::element(&scene.source, "emitters", format!("light weights: {e}"))
            })
        });
        let [uniform, power, area] = light_picks;
        let light_picks = [uniform?, power?, area?];
        let light_bvh = if lights.is_empty() {
            None
        } else {
            let bounds: Vec<_> = lights.iter().map(Light::bounds).collect();
            Some(
                LightBvh::build(&bounds)
                    .map_err(|e| LoadError::element(&scene.source, "emitters", e))?,
            )
        };
        let accel_error = |e: AccelError| {
            LoadError::element(&scene.source, "acceleration structure", e.to_string())
        };
        let emitters = Emitters::build(&primitives, &info).map_err(accel_error)?;
        let accel = Accel::build(primitives, accel).map_err(accel_error)?;
        Ok(Self {
            accel,
            emitters,
            info,
            vertex_normals,
            materials,
            lights,
            light_picks,
            light_bvh,
            environment,
            camera: Camera::new(&scene.camera, scene.film.width, scene.film.height),
            pixel_filter: PixelFilter::new(&scene.film),
        })
    }

    /// The closest surface along `origin + t·direction`, `t < t_max`.
    #[inline]
    pub fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfaceHit> {
        let ray = Ray {
            origin,
            direction,
            t_max,
        };
        let hit = self.accel.closest_hit(&ray)?;
        Some(self.surface_hit(&hit))
    }

    /// [`World::intersect`] of each ray of `rays` into the same place of
    /// `hits`, traced as one batch ([`Accel::closest_hits`]: Embree's packets
    /// for a coherent batch).
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn intersect_batch(
        &self,
        rays: &[Ray],
        hits: &mut [Option<SurfaceHit>],
        coherence: Coherence,
    ) {
        assert_eq!(rays.len(), hits.len(), "one hit per ray");
        // Primitive hits of a chunk of rays, on the stack.
        const CHUNK: usize = 64;
        let mut found = [None; CHUNK];
        for (rays, hits) in rays.chunks(CHUNK).zip(hits.chunks_mut(CHUNK)) {
            let found = &mut found[..rays.len()];
            self.accel.closest_hits(rays, found, coherence);
            for (hit, found) in hits.iter_mut().zip(found.iter()) {
                *hit = found.as_ref().map(|h| self.surface_hit(h));
            }
        }
    }

    /// The nearest emitting surface along `ray` (in `0 < t < ray.t_max`)
    /// and its distance, ignoring every other surface: what a ray that can
    /// only count emission needs. It does count iff nothing lies in front:
    /// `ray` shortened to that distance is unoccluded — then the surface is
    /// the ray's closest hit, the same [`SurfaceHit`] bit for bit. Cheaper
    /// than a closest hit wherever lights are a small part of the scene (where
    /// most primitives emit, it is the closest hit, if that is an emitter).
    /// Inline (into [`World::emission_along`], as a profile-guided build
    /// does: 17 instructions per MIS sample less than the call).
    #[inline]
    pub fn emitter_hit(&self, ray: &Ray) -> Option<(SurfaceHit, f32)> {
        let hit = match &self.emitters {
            Emitters::None => return None,
            Emitters::Own { accel, primitives } => {
                let hit = accel.closest_hit(ray)?;
                geometry::Hit {
                    primitive: primitives[hit.primitive as usize],
                    ..hit
                }
            }
            Emitters::WholeScene => self.accel.closest_hit(ray)?,
        };
        let surface = self.surface_hit(&hit);
        surface.light.is_some().then_some((surface, hit.t))
    }

    /// The emission `ray` can see if nothing lies in front: the nearest
    /// emitter along it ([`World::emitter_hit`]), or, meeting none, the
    /// environment at infinity; `None` when there is neither. The radiance is
    /// what leaves towards the ray's origin (zero from a one-sided light's back).
    /// Always inlined, into the direct integrator's direction samples and the
    /// path tracer's last segments (once its shading became one inlined copy,
    /// this paid: 18 instructions per sample less at depth 2, 22 for MIS).
    #[inline(always)]
    pub fn emission_along(&self, ray: &Ray) -> Option<SeenEmission> {
        match self.emitter_hit(ray) {
            Some((hit, distance)) => Some(SeenEmission {
                radiance: self.emitted(&hit, -ray.direction),
                light: hit.light? as usize,
                point: Some(hit.light_point()),
                distance,
            }),
            None => Some(SeenEmission {
                light: self.environment?,
                radiance: self.environment_radiance(ray.direction),
                point: None,
                distance: f32::INFINITY,
            }),
        }
    }

    /// What shading needs of `hit`. Always inlined, with
    /// [`Accel::surface_point`], into the batch loop (as a profile-guided
    /// build does): the out-of-line call cost 30 instructions per light-area
    /// sample, 100 per path.
    #[inline(always)]
    fn surface_hit(&self, hit: &geometry::Hit) -> SurfaceHit {
        let info = self.info[hit.primitive as usize];
        let surface = self.accel.surface_point(hit);
        // Already unit length (SurfacePoint::normal); no per-hit renormalisation.
        let geometric_normal = surface.normal * info.facing;
        let mut shading_normal = geometric_normal;
        if let Some(first) = info.normals {
            let n = &self.vertex_normals[first as usize..first as usize + 3];
            let (b1, b2) = (hit.b1, hit.b2);
            let sum = n[0] * (1.0 - b1 - b2) + n[1] * b1 + n[2] * b2;
            // glam's `normalize_or_zero` with its test of the reciprocal as
            // two compares (`is_finite` compiles to a float classification
            // in integer instructions); where it passes, `sum · rcp` is not
            // zero, so a sum that cannot be normalised keeps the geometric
            // normal exactly as before.
            let rcp = 1.0 / sum.length();
            if rcp > 0.0 && rcp <= f32::MAX {
                let interpolated = sum * rcp;
                // Keep the shading normal on the geometric front side.
                shading_normal = if interpolated.dot(geometric_normal) < 0.0 {
                    -interpolated
                } else {
                    interpolated
                };
            }
        }
        SurfaceHit {
            position: surface.position,
            geometric_normal,
            shading_normal,
            uv: surface.uv,
            light: info.light,
            material: info.material,
        }
    }

    /// The material of a hit surface.
    #[inline]
    pub fn material(&self, hit: &SurfaceHit) -> &Material {
        &self.materials[hit.material as usize]
    }

    /// A ray origin just off `hit`'s surface on the side `direction` leaves to.
    #[inline]
    pub fn spawn_origin(&self, hit: &SurfaceHit, direction: Vec3) -> Vec3 {
        geometry::offset_ray_origin(hit.position, hit.geometric_normal, direction)
    }

    /// Whether nothing blocks the segment from `hit` along the unit direction
    /// `wi` for `distance` (infinite: to the environment).
    #[inline]
    pub fn unoccluded(&self, hit: &SurfaceHit, wi: Vec3, distance: f32) -> bool {
        let shadow = self.shadow_ray(&mut hit.spawn_origins(), wi, distance);
        !self.accel.occluded(&shadow)
    }

    /// The shadow ray of [`World::unoccluded`]: from just off the surface
    /// point of `from` along the unit direction `wi`, ending short of the
    /// point `distance` away (or unbounded when `distance` is infinite).
    /// Always inlined: the path tracer's call passes the vertex's origins in
    /// registers (20 instructions less per path than the out-of-line call).
    #[inline(always)]
    pub fn shadow_ray(&self, from: &mut SpawnOrigins, wi: Vec3, distance: f32) -> Ray {
        let origin = from.towards(wi);
        if !distance.is_finite() {
            return Ray {
                origin,
                direction: wi,
                t_max: f32::INFINITY,
            };
        }
        // Aim from the offset origin at the light point itself (a ray along
        // `wi` from the offset origin passes beside it, and at grazing
        // incidence meets a sphere light well before it), and stop short of
        // the light's surface so that it does not occlude itself.
        let to = from.position() + wi * distance - origin;
        let length = to.length();
        Ray {
            origin,
            direction: to / length,
            t_max: length * (1.0 - SHADOW_EPSILON),
        }
    }

    /// Whether each ray of `rays` (shadow rays: [`World::shadow_ray`]) is
    /// blocked, into the same place of `occluded`, traced as one batch
    /// ([`Accel::occluded_batch`]).
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn occluded_batch(&self, rays: &[Ray], occluded: &mut [bool], coherence: Coherence) {
        assert_eq!(rays.len(), occluded.len(), "one flag per ray");
        self.accel.occluded_batch(rays, occluded, coherence);
    }

    /// All lights; area lights first, in shape order.
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// The index of the constant environment light, if any.
    pub fn environment(&self) -> Option<usize> {
        self.environment
    }

    /// Pick a light for `ctx` from the `pick` distribution, with its
    /// probability; `None` where none can be picked (no lights, or under
    /// [`LightPick::Bvh`] none that can reach `ctx`).
    #[inline]
    pub fn pick_light_with(
        &self,
        pick: LightPick,
        ctx: &LightContext,
        u: f32,
    ) -> Option<(usize, Pdf<Discrete>)> {
        if pick == LightPick::Bvh {
            let (light, probability) = self.light_bvh.as_ref()?.sample(ctx, u)?;
            return Some((light, Pdf::new(probability)));
        }
        let sample = self.light_picks[pick as usize].as_ref()?.sample(u);
        Some((sample.index, sample.probability))
    }

    /// [`World::pick_light_with`] of the number `draw` returns, drawn only
    /// when there is a choice: with one light, that light and its probability
    /// 1 without a random number or a look-up — the same pick, one dimension
    /// fewer to compute (a single weight's `w / w` is exactly 1, whichever
    /// distribution).
    #[inline]
    pub fn choose_light(
        &self,
        pick: LightPick,
        ctx: &LightContext,
        draw: impl FnOnce() -> f32,
    ) -> Option<(usize, Pdf<Discrete>)> {
        match self.lights.len() {
            1 => Some((0, Pdf::new(1.0))),
            _ => self.pick_light_with(pick, ctx, draw()),
        }
    }

    /// The probability that [`World::choose_light`] for `ctx` picks `light`
    /// from the `pick` distribution.
    #[inline]
    pub fn light_probability_with(
        &self,
        pick: LightPick,
        light: usize,
        ctx: &LightContext,
    ) -> Pdf<Discrete> {
        if self.lights.len() == 1 {
            return Pdf::new(1.0);
        }
        if pick == LightPick::Bvh {
            return self
                .light_bvh
                .as_ref()
                .map_or(Pdf::ZERO, |tree| Pdf::new(tree.probability(ctx, light)));
        }
        self.light_picks[pick as usize]
            .as_ref()
            .map_or(Pdf::ZERO, |d| d.probability(light))
    }

    /// Radiance the surface at `hit` emits towards the unit direction `w`.
    #[inline]
    pub fn emitted(&self, hit: &SurfaceHit, w: Vec3) -> Rgb {
        hit.light.map_or(Rgb::ZERO, |l| {
            self.lights[l as usize].emitted(&hit.light_point(), w)
        })
    }

    /// Radiance arriving from the environment along the ray direction `direction`.
    #[inline]
    pub fn environment_radiance(&self, direction: Vec3) -> Rgb {
        self.environment.map_or(Rgb::ZERO, |env| {
            self.lights[env].radiance_from_infinity(direction)
        })
    }

    /// Number of primitives in the BVH.
    pub fn primitive_count(&self) -> usize {
        self.info.len()
    }

    /// The first dimension block of the integrators: 1 when the camera has
    /// a lens (it draws its aperture from block 0), else 0
    /// ([`crate::integrator::dimensions`]).
    #[inline]
    pub fn first_block(&self) -> u32 {
        u32::from(self.camera.has_aperture())
    }
}

/// Relative shortening of shadow rays towards a light point.
const SHADOW_EPSILON: f32 = 1e-4;
