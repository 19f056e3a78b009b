//! `RenderScene`: a validated scene in the form the renderers consume (f32,
//! normalised, grids loaded, caches baked).
//!
//! How it works: [`RenderScene::build`] checks every value of a [`Scene`] against
//! the range the renderer handles (naming the key and value when one is outside),
//! resolves a grid file relative to the scene's folder (or among the embedded
//! assets for a preset), bakes a procedural density into a grid when the scene
//! asks for it, and bakes the optical depth toward the light when asked.
//!
//! Numerical limits: coefficients, densities and radiometric values above
//! [`MAX_VALUE`] are refused. Products of such values with phase values (at most
//! ~4e13 at |g| = 1 - 6e-8) and step lengths stay far below f32's 3.4e38, which is
//! what keeps every pixel finite at the extremes.

use crate::camera::Camera;
use crate::density::{self, Density, DensityField, Grid, NoiseDensity};
use crate::error::SceneError;
use crate::phase::PhaseFunction;
use crate::scene::{DensityDesc, March, Quadrature, Scene, ShapeKind, Termination};
use crate::shape::Shape;
use glam::Vec3;
use std::path::PathBuf;
use std::sync::Arc;

/// Largest coefficient, density, irradiance, emission or background accepted.
pub const MAX_VALUE: f64 = 1e12;
/// Largest |coordinate| of the camera and volume.
pub const MAX_COORD: f64 = 1e6;
/// Most subsegments per ray (camera or light).
pub const MAX_STEPS: u32 = 1_000_000;
/// Largest bake resolution along the longest axis.
pub const MAX_BAKE_RES: u32 = 1024;

/// What a baked density grid depends on.
#[derive(Clone, Debug, PartialEq)]
struct DensityKey {
    noise: crate::scene::NoiseDesc,
    shape: Shape,
    res: u32,
}

/// What a baked light-depth grid depends on (not sigma: it stores optical depth
/// per unit extinction).
#[derive(Clone, Debug, PartialEq)]
struct LightKey {
    density: DensityDesc,
    bake_density: u32,
    shape: Shape,
    dir_to_light: [f32; 3],
    light_steps: u32,
    res: u32,
}

/// Grids baked by earlier builds, reused by [`RenderScene::build_cached`].
#[derive(Clone, Debug, Default)]
pub struct BakeCache {
    density: Option<(DensityKey, Arc<Grid>)>,
    light: Option<(LightKey, Arc<Grid>)>,
}

/// Where relative paths in a scene (grid files) are resolved.
#[derive(Clone, Debug)]
pub enum AssetSource {
    /// Relative to this folder (the scene file's).
    Dir(PathBuf),
    /// Among the assets embedded in the binary (presets).
    Embedded,
}

/// The medium's coefficients and density.
#[derive(Clone, Debug)]
pub struct Medium {
    /// Absorption per unit length at density 1.
    pub sigma_a: Vec3,
    /// Scattering per unit length at density 1.
    pub sigma_s: Vec3,
    /// sigma_a + sigma_s.
    pub sigma_t: Vec3,
    /// Phase function (isotropic when g = 0).
    pub phase: PhaseFunction,
    /// HG asymmetry as given (the general path evaluates HG with it even at 0).
    pub g: f32,
    /// Emitted radiance Le, if the scene has emission.
    pub emission: Option<Vec3>,
    /// The density field (a baked grid when the scene baked its noise).
    pub density: Density,
}

impl Medium {
    /// True when there is any scattering to compute.
    pub fn scatters(&self) -> bool {
        self.sigma_s.max_element() > 0.0
    }
}

/// The directional light.
#[derive(Clone, Copy, Debug)]
pub struct DirectionalLight {
    /// Unit vector from any point toward the light.
    pub dir_to_light: Vec3,
    /// Irradiance on a plane perpendicular to the light.
    pub irradiance: Vec3,
}

/// Integrator settings in renderer units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    /// Subsegments per camera ray (used when `step_length` is `None`).
    pub steps: u32,
    /// Subsegment length, overriding `steps`.
    pub step_length: Option<f32>,
    /// Subsegments per marched light ray.
    pub light_steps: u32,
    /// Random sample position in each subsegment.
    pub jitter: bool,
    /// Random point in each pixel.
    pub pixel_jitter: bool,
    /// Marching direction.
    pub march: March,
    /// Per-subsegment quadrature.
    pub quadrature: Quadrature,
    /// Early termination (forward marching only).
    pub termination: Termination,
    /// Transmittance threshold of termination.
    pub roulette_threshold: f32,
    /// Roulette factor d >= 1.
    pub roulette_d: f32,
    /// Random seed.
    pub seed: u32,
}

impl IntegratorSettings {
    /// Subsegments for a chord of `length`.
    #[inline]
    pub fn step_count(&self, length: f32) -> u32 {
        match self.step_length {
            None => self.steps,
            Some(l) => ((length / l).ceil() as u32).clamp(1, MAX_STEPS),
        }
    }
}

/// A scene ready to render.
#[derive(Clone, Debug)]
pub struct RenderScene {
    /// The description this was built from.
    pub scene: Scene,
    /// The camera.
    pub camera: Camera,
    /// The volume's boundary.
    pub shape: Shape,
    /// The medium.
    pub medium: Medium,
    /// The light.
    pub light: DirectionalLight,
    /// Radiance behind the volume.
    pub background: Vec3,
    /// Integrator settings.
    pub settings: IntegratorSettings,
    /// Optical depth toward the light per unit of sigma_t, when baked.
    pub light_cache: Option<Arc<Grid>>,
}

fn finite(key: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() { Ok(v) } else { Err(SceneError::invalid(key, v, "must be a finite number")) }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<f32, SceneError> {
    finite(key, v)?;
    if v < lo || v > hi {
        return Err(SceneError::invalid(key, v, format!("must lie in [{lo}, {hi}]")));
    }
    Ok(v as f32)
}

fn non_negative(key: &str, v: f64) -> Result<f32, SceneError> {
    in_range(key, v, 0.0, MAX_VALUE)
}

fn rgb(key: &str, v: &crate::scene::Rgb) -> Result<Vec3, SceneError> {
    for c in v.0 {
        if !c.is_finite() || !(0.0..=MAX_VALUE).contains(&c) {
            return Err(SceneError::invalid(key, v.0, format!("every channel must be finite and in [0, {MAX_VALUE}]")));
        }
    }
    Ok(v.to_vec3())
}

fn point(key: &str, v: [f64; 3]) -> Result<Vec3, SceneError> {
    for c in v {
        if !c.is_finite() || c.abs() > MAX_COORD {
            return Err(SceneError::invalid(key, v, format!("coordinates must be finite with |x| <= {MAX_COORD}")));
        }
    }
    Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
}

fn steps(key: &str, v: u32) -> Result<u32, SceneError> {
    if v == 0 || v > MAX_STEPS {
        return Err(SceneError::invalid(key, v, format!("must be an integer in [1, {MAX_STEPS}]")));
    }
    Ok(v)
}

fn bake_res(key: &str, v: u32) -> Result<u32, SceneError> {
    if v == 1 || v > MAX_BAKE_RES {
        return Err(SceneError::invalid(key, v, format!("must be 0 (off) or in [2, {MAX_BAKE_RES}]")));
    }
    Ok(v)
}

/// Validates the scene-level shape.
pub fn build_shape(scene: &Scene) -> Result<Shape, SceneError> {
    let v = &scene.volume;
    match v.shape {
        ShapeKind::Sphere => {
            if v.min.is_some() || v.max.is_some() {
                return Err(SceneError::invalid(
                    "volume.min/max",
                    "set",
                    "only a box volume has min and max; use center and radius for shape = \"sphere\"",
                ));
            }
            let center = point("volume.center", v.center.unwrap_or([0.0; 3]))?;
            let radius = v.radius.unwrap_or(1.0);
            let radius = in_range("volume.radius", radius, 0.0, MAX_COORD)?;
            if radius <= 0.0 {
                return Err(SceneError::invalid("volume.radius", v.radius, "must be > 0"));
            }
            Ok(Shape::Sphere { center, radius })
        }
        ShapeKind::Box => {
            if v.center.is_some() || v.radius.is_some() {
                return Err(SceneError::invalid(
                    "volume.center/radius",
                    "set",
                    "only a sphere volume has center and radius; use min and max for shape = \"box\"",
                ));
            }
            let min = point("volume.min", v.min.unwrap_or([-1.0; 3]))?;
            let max = point("volume.max", v.max.unwrap_or([1.0; 3]))?;
            if !max.cmpgt(min).all() {
                return Err(SceneError::invalid(
                    "volume.max",
                    v.max,
                    format!("must exceed volume.min = {min} on every axis"),
                ));
            }
            Ok(Shape::Box { min, max })
        }
    }
}

/// Validates `medium.density` and loads or constructs the field (unbaked).
fn build_density(scene: &Scene, shape: Shape, assets: &AssetSource) -> Result<Density, SceneError> {
    match &scene.medium.density {
        DensityDesc::Constant(d) => Ok(Density::Constant(non_negative("medium.density", *d)?)),
        DensityDesc::Noise(n) => {
            non_negative("medium.density.scale", n.scale)?;
            in_range("medium.density.frequency", n.frequency, 1e-6, 1e6)?;
            if !(1..=16).contains(&n.octaves) {
                return Err(SceneError::invalid("medium.density.octaves", n.octaves, "must be in [1, 16]"));
            }
            in_range("medium.density.lacunarity", n.lacunarity, 1e-3, 16.0)?;
            in_range("medium.density.gain", n.gain, 0.0, 4.0)?;
            in_range("medium.density.offset", n.offset, -16.0, 16.0)?;
            in_range("medium.density.falloff_start", n.falloff_start, 0.0, 16.0)?;
            in_range("medium.density.falloff_end", n.falloff_end, 0.0, 16.0)?;
            if n.falloff_end <= n.falloff_start {
                return Err(SceneError::invalid(
                    "medium.density.falloff_end",
                    n.falloff_end,
                    format!("must exceed falloff_start = {}", n.falloff_start),
                ));
            }
            Ok(Density::Noise(Arc::new(NoiseDensity::new(n.clone(), shape))))
        }
        DensityDesc::Grid(g) => {
            let scale = non_negative("medium.density.scale", g.scale)?;
            let Shape::Box { min, max } = shape else {
                return Err(SceneError::invalid(
                    "volume.shape",
                    "sphere",
                    "a grid density fills a box: set volume.shape = \"box\" with min and max",
                ));
            };
            let grid = crate::assets::load_grid(assets, &g.path)?;
            let grid = grid
                .placed_in(min, max)
                .ok_or_else(|| SceneError::invalid("volume.max", max, "must exceed volume.min"))?;
            let grid = grid.scaled(scale);
            if !grid.max_value().is_finite() {
                return Err(SceneError::invalid(
                    "medium.density.scale",
                    g.scale,
                    "overflows the grid's values to infinity",
                ));
            }
            Ok(Density::Grid(Arc::new(grid)))
        }
    }
}

/// Optical depth per unit sigma_t from each voxel centre of a grid over the
/// shape's bounds toward the light, by `light_steps` midpoint samples.
pub fn bake_light_depth(
    density: &(impl DensityField + ?Sized),
    shape: Shape,
    dir_to_light: Vec3,
    light_steps: u32,
    res: u32,
) -> Grid {
    let (lo, hi) = shape.bounds();
    let field = LightDepth { density, shape, dir_to_light, light_steps };
    density::bake_grid(&field, lo, hi, res)
}

struct LightDepth<'a, D: ?Sized> {
    density: &'a D,
    shape: Shape,
    dir_to_light: Vec3,
    light_steps: u32,
}

impl<D: DensityField + ?Sized> DensityField for LightDepth<'_, D> {
    fn density(&self, p: Vec3) -> f32 {
        let ray = crate::camera::Ray { origin: p, dir: self.dir_to_light };
        // From outside the shape the ray may still cross it: integrate the crossing.
        let Some((t0, t1)) = self.shape.intersect(&ray) else {
            return 0.0;
        };
        let dl = (t1 - t0) / self.light_steps as f32;
        let mut sum = 0.0f32;
        for j in 0..self.light_steps {
            sum += self.density.density(ray.at(t0 + (j as f32 + 0.5) * dl)).min(crate::integrator::MAX_DENSITY);
        }
        (sum * dl).min(crate::integrator::MAX_DENSITY)
    }
}

impl RenderScene {
    /// Validates `scene` and prepares it; grid paths resolve against `assets`.
    pub fn build(scene: &Scene, assets: &AssetSource) -> Result<Self, SceneError> {
        Self::build_cached(scene, assets, &mut BakeCache::default())
    }

    /// [`Self::build`], reusing grids baked by an earlier build when what they
    /// depend on is unchanged (the viewer rebuilds on every edit: a change of
    /// sigma or g must not rebake a 256^3 grid).
    pub fn build_cached(scene: &Scene, assets: &AssetSource, cache: &mut BakeCache) -> Result<Self, SceneError> {
        let c = &scene.camera;
        let eye = point("camera.eye", c.eye)?;
        let target = point("camera.target", c.target)?;
        let up = point("camera.up", c.up)?;
        let fov = in_range("camera.fov_y_deg", c.fov_y_deg, 0.01, 179.0)?;
        let camera = Camera::look_at(eye, target, up, fov).ok_or_else(|| {
            SceneError::invalid(
                "camera",
                (c.eye, c.target, c.up),
                "eye and target must differ and up must not be parallel to the view direction",
            )
        })?;

        let shape = build_shape(scene)?;
        let m = &scene.medium;
        let sigma_a = rgb("medium.sigma_a", &m.sigma_a)?;
        let sigma_s = rgb("medium.sigma_s", &m.sigma_s)?;
        let g = finite("medium.g", m.g)? as f32;
        if g.abs() >= 1.0 {
            return Err(SceneError::invalid(
                "medium.g",
                m.g,
                "|g| must be < 1: at |g| = 1 Henyey-Greenstein is a delta distribution with no finite value (use e.g. 0.9999)",
            ));
        }
        let emission = m.emission.as_ref().map(|e| rgb("medium.emission", e)).transpose()?;
        let mut density = build_density(scene, shape, assets)?;

        let l = &scene.light;
        let dir = point("light.dir_to_light", l.dir_to_light)?;
        let dir_to_light = dir
            .try_normalize()
            .ok_or_else(|| SceneError::invalid("light.dir_to_light", l.dir_to_light, "must not be the zero vector"))?;
        let irradiance = rgb("light.irradiance", &l.irradiance)?;
        let background = rgb("background", &scene.background)?;

        let r = &scene.render;
        let step_length = r.step_length.map(|len| in_range("render.step_length", len, 1e-9, MAX_COORD)).transpose()?;
        let settings = IntegratorSettings {
            steps: steps("render.steps", r.steps)?,
            step_length,
            light_steps: steps("render.light_steps", r.light_steps)?,
            jitter: r.jitter,
            pixel_jitter: r.pixel_jitter,
            march: r.march,
            quadrature: r.quadrature,
            termination: r.termination,
            roulette_threshold: in_range("render.roulette_threshold", r.roulette_threshold, 0.0, 1.0)?,
            roulette_d: in_range("render.roulette_d", r.roulette_d, 1.0, MAX_VALUE)?,
            seed: r.seed,
        };
        in_range("render.exposure", r.exposure, -64.0, 64.0)?;
        let bake_density = bake_res("render.bake_density", r.bake_density)?;
        let bake_light = bake_res("render.bake_light", r.bake_light)?;

        if let (Density::Noise(n), true) = (&density, bake_density > 0) {
            let key = DensityKey { noise: n.desc().clone(), shape, res: bake_density };
            let grid = match &cache.density {
                Some((k, g)) if *k == key => g.clone(),
                _ => {
                    let (lo, hi) = shape.bounds();
                    let g = Arc::new(density::bake_grid(n.as_ref(), lo, hi, bake_density));
                    cache.density = Some((key, g.clone()));
                    g
                }
            };
            density = Density::Grid(grid);
        }
        let light_cache = if bake_light > 0 && !density.is_constant() && sigma_s.max_element() > 0.0 {
            let key = LightKey {
                density: scene.medium.density.clone(),
                bake_density,
                shape,
                dir_to_light: dir_to_light.to_array(),
                light_steps: settings.light_steps,
                res: bake_light,
            };
            Some(match &cache.light {
                Some((k, g)) if *k == key => g.clone(),
                _ => {
                    let g = Arc::new(bake_light_depth(&density, shape, dir_to_light, settings.light_steps, bake_light));
                    cache.light = Some((key, g.clone()));
                    g
                }
            })
        } else {
            None
        };

        Ok(Self {
            scene: scene.clone(),
            camera,
            shape,
            medium: Medium {
                sigma_a,
                sigma_s,
                sigma_t: sigma_a + sigma_s,
                phase: PhaseFunction::from_g(g),
                g,
                emission,
                density,
            },
            light: DirectionalLight { dir_to_light, irradiance },
            background,
            settings,
            light_cache,
        })
    }
}
