//! `RenderScene`: a validated scene in the form the renderers consume (f32,
//! normalised, grids loaded, caches baked).
//!
//! How it works: [`RenderScene::build`] checks every value of a [`Scene`] against
//! the range the renderer handles (`validate`, naming the key and value when one
//! is outside; the ranges are in [`crate::limits`]), resolves a grid file through
//! an [`crate::AssetSource`], bakes a procedural density into a grid when the
//! scene asks for it, and bakes the optical depth toward the light when asked
//! (`bake`, reusing earlier bakes through a [`BakeCache`]).

pub mod auto_bake;
mod bake;
mod build;
mod checks;
pub mod sequence;
pub mod smoke;
mod validate;
pub mod vdb;
mod velocity;

pub use bake::{BakeCache, bake_light_depth};
pub use validate::build_shape;
pub use velocity::LazyVelocity;

use crate::camera::Camera;
use crate::density::Grid;
use crate::limits::MAX_STEPS;
use crate::medium::{Majorant, Medium};
use crate::scene::{FreeFlight, IntegratorKind, March, Quadrature, Scene, Termination, TransmittanceEstimator};
use crate::shape::Shape;
use glam::Vec3;
use std::sync::Arc;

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
    /// How the random numbers relate across frames and pixels.
    pub sampler: crate::rng::SamplerKind,
    /// Skip subsegments in empty majorant cells (ray marcher).
    pub skip_empty: bool,
    /// Which integrator renders.
    pub integrator: IntegratorKind,
    /// Scattering events per path (volpath).
    pub max_bounces: u32,
    /// Shadow-ray transmittance estimator (volpath).
    pub transmittance: TransmittanceEstimator,
    /// Free-flight sampling of volpath's path segments.
    pub free_flight: FreeFlight,
    /// Majorant cells along the longest axis.
    pub majorant_res: u32,
    /// The ray marcher's octaves of multiple scattering (1: single scattering).
    pub octaves: crate::integrator::ray_march::octaves::Octaves,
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
    /// The medium (its majorant included).
    pub medium: Medium,
    /// The light.
    pub light: DirectionalLight,
    /// Radiance behind the volume.
    pub background: Vec3,
    /// The background is an environment that lights the medium too.
    pub background_lights: bool,
    /// Integrator settings.
    pub settings: IntegratorSettings,
    /// The baked light depth: optical depth toward the light per unit of
    /// sigma_t at each voxel centre, when the scene bakes it (`render.bake_light`).
    pub light_depth: Option<Arc<Grid>>,
    /// For a vdb density: which grid of the file was read and what it holds
    /// (the CLI prints it, the viewer's status bar shows it).
    pub density_report: Option<String>,
    /// For a vdb density: what its sparse grid holds (kept when the auto bake
    /// renders a dense copy of it instead).
    pub sparse_stats: Option<crate::density::SparseStats>,
    /// For a vdb density: its file's velocity (a vector grid `velocity` or
    /// `vel`), read on first use: by the build with motion blur, else only
    /// when the ray probe shows the speed along the ray.
    pub velocity: Option<LazyVelocity>,
    /// The frame shown, for a sequence density.
    pub shown_frame: Option<sequence::ShownFrame>,
    /// The frame shown, for a smoke simulation.
    pub smoke: Option<smoke::SmokeFrame>,
}

impl RenderScene {
    /// The frame shown: of a sequence, or a simulation's step; `None` for a still scene.
    pub fn frame(&self) -> Option<i64> {
        self.shown_frame.as_ref().map(|s| s.frame).or(self.smoke.as_ref().map(|s| s.step as i64))
    }

    /// What is legal but will cost far more than the user may expect, found only
    /// once the scene is built (the description's own are
    /// [`Scene::warnings`]): volpath on a majorant grid whose optical depth
    /// across the volume is above [`crate::limits::VOLPATH_WARN_OPTICAL_DEPTH`].
    /// Delta and ratio tracking take a tentative collision per unit of that
    /// depth, so a ray through a loose cell of such a medium (near its edges,
    /// where the density falls but the cell's bound does not) looks the density
    /// up about that many times; the ray marcher's cost does not depend on it.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some((depth, sigma_bar, diagonal)) = self.volpath_optical_depth()
            && depth > crate::limits::VOLPATH_WARN_OPTICAL_DEPTH
        {
            out.push(format!(
                "volpath: the majorant's optical depth across the volume is {depth:.2e} (sigma_bar up to \
                 {sigma_bar:.2e} over a {diagonal:.3} diagonal); delta and ratio tracking take up to about that \
                 many density lookups a ray, so a frame may take minutes or hours. Lower medium.sigma_a / \
                 medium.sigma_s (or render.majorant_scale), or use render.integrator = \"ray_march\", whose cost \
                 does not depend on it"
            ));
        }
        out
    }

    /// volpath on a majorant grid: (the largest majorant times the volume's
    /// diagonal, that majorant, the diagonal). `None` for the ray marcher and for
    /// a homogeneous medium (whose majorant is the density: no null collisions).
    pub fn volpath_optical_depth(&self) -> Option<(f32, f32, f32)> {
        if self.settings.integrator != IntegratorKind::Volpath {
            return None;
        }
        let Majorant::Grid(g) = &self.medium.majorant else { return None };
        let (lo, hi) = g.bounds_box();
        let diagonal = (hi - lo).length();
        let sigma_bar = g.max_value() * self.medium.sigma_bar_scale();
        Some((sigma_bar * diagonal, sigma_bar, diagonal))
    }
}

#[cfg(test)]
mod tests {
    use crate::load_preset;

    #[test]
    fn bakes_larger_than_a_grid_may_be_are_refused_by_key() {
        for key in ["render.bake_density", "render.bake_light"] {
            let e = load_preset("scratchapixel_noise", &[format!("{key}=1024")]).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("268435456"), "{e}");
        }
        // 645^3 fits, 646^3 does not (the noise preset's volume is a cube).
        let shape = load_preset("scratchapixel_noise", &[]).unwrap().shape;
        assert!(super::validate::bake_fits("k", 645, shape).is_ok());
        assert!(super::validate::bake_fits("k", 646, shape).is_err());
    }

    #[test]
    fn volpath_warns_only_where_tracking_would_crawl() {
        for (name, _) in crate::presets::PRESETS {
            let built = load_preset(name, &["render.integrator=volpath".into()]).unwrap();
            let depth = built.volpath_optical_depth().map_or(0.0, |d| d.0);
            eprintln!("{name}: majorant optical depth across the volume {depth:.1}");
            // Every preset is below a hundredth of the threshold.
            assert!(depth < 1e-2 * crate::limits::VOLPATH_WARN_OPTICAL_DEPTH, "{name}: {depth}");
            assert!(built.warnings().is_empty(), "{name}: {:?}", built.warnings());
        }
        let dense = |set: &str| {
            load_preset("baked_cloud", &["render.integrator=volpath".into(), set.into()]).unwrap().warnings()
        };
        let w = dense("medium.sigma_a=1e8");
        assert_eq!(w.len(), 1, "{w:?}");
        // 1e8 times the preset's depth per unit of sigma_t (32.8 / 1.0).
        assert!(w[0].contains("is 3.28e9 "), "{w:?}");
        assert_eq!(dense("render.majorant_scale=1e6").len(), 1);
        // The ray marcher's cost does not grow with the depth: no warning.
        let marched = load_preset("baked_cloud", &["medium.sigma_a=1e8".into()]).unwrap();
        assert!(marched.warnings().is_empty());
    }
}
