//! [`RenderScene::build`]: validation, density and light bakes, in that order.

use super::bake::{BakeCache, LightBake};
use super::checks::{finite, in_range, int_in_range, point, rgb, steps};
use super::validate::{bake_fits, bake_res, build_density, build_shape};
use super::{DirectionalLight, IntegratorSettings, RenderScene};
use crate::assets::AssetSource;
use crate::camera::Camera;
use crate::density::Density;
use crate::error::SceneError;
use crate::integrator::ray_march::octaves::Octaves;
use crate::limits;
use crate::medium::majorant::ConstantMajorant;
use crate::medium::phase::PhaseFunction;
use crate::medium::{Majorant, Medium};
use crate::scene::Scene;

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
        let fov = in_range("camera.fov_y_deg", c.fov_y_deg, &limits::FOV_Y_DEG)?;
        let camera = Camera::look_at(eye, target, up, fov).ok_or_else(|| {
            SceneError::invalid(
                "camera",
                (c.eye, c.target, c.up),
                "eye and target must differ and up must not be parallel to the view direction",
            )
        })?;

        // A sequence is read as the single file of the frame shown; the caches
        // below are keyed by that file's description.
        scene.animation.check()?;
        let shown = super::sequence::frame_desc(scene, assets, cache)?;
        let density_desc = match &shown {
            Some(s) => crate::scene::DensityDesc::Vdb(s.desc.clone()),
            None => scene.medium.density.clone(),
        };
        let vdb = match &density_desc {
            crate::scene::DensityDesc::Vdb(v) => Some(cache.vdb(v, assets)?),
            _ => None,
        };
        // Motion blur: the velocity, read now, and how far it moves a lookup.
        let shutter = super::velocity::shutter(scene.render.shutter)?;
        let velocity_scale = in_range("render.velocity_scale", scene.render.velocity_scale, &limits::VELOCITY_SCALE)?;
        let velocity = match (&density_desc, &vdb) {
            (crate::scene::DensityDesc::Vdb(desc), Some(v)) => Some(cache.velocity(desc, v, assets, velocity_scale)),
            _ => None,
        };
        let motion = super::velocity::motion(shutter, scene.animation.fps, velocity.as_ref())?;
        let reach = motion.as_ref().map_or(glam::Vec3::ZERO, |m| m.reach());
        // A grid without active voxels has no box of its own: the default volume.
        // With a shutter the density is seen up to `reach` beyond its voxels
        // (a lookup at p reads p - v dt), so the default volume grows by it:
        // else the streak's leading edge would be cut at the grid's box.
        let grid_box = vdb.as_ref().and_then(|v| v.grid.world_bounds()).map(|(lo, hi)| (lo - reach, hi + reach));
        if let Some((lo, hi)) = grid_box {
            for (key, p) in [("volume.min", lo), ("volume.max", hi)] {
                point(key, p.as_dvec3().to_array()).map_err(|_| {
                    SceneError::invalid(
                        "medium.density",
                        (lo.to_array(), hi.to_array()),
                        format!(
                            "the grid's world box is beyond |x| <= {}: give volume.min and volume.max, or fit = true",
                            crate::limits::MAX_COORD
                        ),
                    )
                })?;
            }
        }
        let shape = build_shape(scene, grid_box)?;
        let m = &scene.medium;
        if m.sigma_t.is_some() || m.albedo.is_some() {
            // Scene text has them resolved when read (scene::load); in code
            // sigma_a and sigma_s would be given beside them.
            return Err(SceneError::invalid(
                "medium.sigma_t / medium.albedo",
                (m.sigma_t, m.albedo),
                "are read from scene text into sigma_a and sigma_s; a scene made in code gives the medium with \
                 MediumDesc::set_extinction",
            ));
        }
        let sigma_a = rgb("medium.sigma_a", &m.sigma_a)?;
        let sigma_s = rgb("medium.sigma_s", &m.sigma_s)?;
        let g = finite("medium.g", m.g)? as f32;
        if g.abs() >= 1.0 {
            // Checked in f32, which the renderers compute in: a value just below 1
            // can round to 1 there.
            let reason = if m.g.abs() < 1.0 {
                "rounds to |g| = 1 in single precision, where Henyey-Greenstein is a delta distribution; \
                 the largest |g| is 0.99999994 (use e.g. 0.9999)"
            } else {
                "|g| must be < 1: at |g| = 1 Henyey-Greenstein is a delta distribution with no finite value (use e.g. 0.9999)"
            };
            return Err(SceneError::invalid("medium.g", m.g, reason));
        }
        // A smoke simulation, stepped to the frame shown.
        let smoke = match &scene.medium.density {
            crate::scene::DensityDesc::Smoke(desc) => Some(super::smoke::smoke_frame(scene, desc, shape, cache)?),
            _ => None,
        };
        let emission = match (&m.emission, &smoke) {
            (None, _) => None,
            (Some(crate::scene::EmissionDesc::Constant(e)), _) => {
                Some(crate::emission::Emission::Constant(rgb("medium.emission", e)?))
            }
            (Some(table), Some(frame)) => Some(super::smoke::smoke_emission(table, frame)?),
            (Some(table), None) => Some(cache.emission(table, vdb.as_ref(), assets)?),
        };
        let mut density = match (&vdb, &smoke) {
            (Some(v), _) => Density::Sparse(v.grid.clone()),
            (None, Some(frame)) => Density::Sparse(frame.density.clone()),
            (None, None) => build_density(scene, shape, assets)?,
        };
        // The caches below tell a sequence's or a simulation's frames apart.
        let frame = shown.as_ref().map(|s| s.frame).or(smoke.as_ref().map(|s| s.step as i64));
        let density_id = super::bake::DensityId { desc: density_desc.clone(), frame, assets: format!("{assets:?}") };

        let l = &scene.light;
        let dir = point("light.dir_to_light", l.dir_to_light)?;
        let dir_to_light = dir
            .try_normalize()
            .ok_or_else(|| SceneError::invalid("light.dir_to_light", l.dir_to_light, "must not be the zero vector"))?;
        let irradiance = rgb("light.irradiance", &l.irradiance)?;
        let background = rgb("background", &scene.background)?;

        let r = &scene.render;
        let step_length =
            r.step_length.map(|len| in_range("render.step_length", len, &limits::STEP_LENGTH)).transpose()?;
        let settings = IntegratorSettings {
            steps: steps("render.steps", r.steps)?,
            step_length,
            light_steps: steps("render.light_steps", r.light_steps)?,
            jitter: r.jitter,
            pixel_jitter: r.pixel_jitter,
            march: r.march,
            quadrature: r.quadrature,
            termination: r.termination,
            roulette_threshold: in_range(
                "render.roulette_threshold",
                r.roulette_threshold,
                &limits::ROULETTE_THRESHOLD,
            )?,
            roulette_d: in_range("render.roulette_d", r.roulette_d, &limits::ROULETTE_D)?,
            seed: r.seed,
            sampler: r.sampler,
            skip_empty: r.skip_empty,
            integrator: r.integrator,
            max_bounces: int_in_range("render.max_bounces", r.max_bounces, &limits::MAX_BOUNCES)?,
            transmittance: r.transmittance,
            free_flight: r.free_flight,
            majorant_res: int_in_range("render.majorant_res", r.majorant_res, &limits::MAJORANT_RES)?,
            octaves: Octaves::from_keys(r.octaves, r.octave_a, r.octave_b, r.octave_c, r.integrator)?,
        };
        let majorant_scale = in_range("render.majorant_scale", r.majorant_scale, &limits::MAJORANT_SCALE)?;
        in_range("display.exposure", scene.display.exposure, &limits::EXPOSURE_STOPS)?;
        crate::denoise::settings_for(scene)?;
        let bake_density = bake_res("render.bake_density", r.bake_density)?;
        let bake_light = bake_res("render.bake_light", r.bake_light)?;

        // Both sizes are checked before either bake is made (a baked noise is as
        // constant as the noise: `is_constant` answers the same before and after).
        let bakes = scene.bakes();
        let (bakes_density, bakes_light) = (bakes.density, bakes.light);
        if bakes_density {
            bake_fits("render.bake_density", bake_density, shape)?;
        }
        if bakes_light {
            bake_fits("render.bake_light", bake_light, shape)?;
        }
        if let (Density::Noise(n), true) = (&density, bakes_density) {
            density = Density::Grid(cache.density_grid(n, shape, bake_density));
        }
        let sparse_stats = match &density {
            Density::Sparse(g) => Some(g.stats()),
            _ => None,
        };
        // An OpenVDB density under the ray marcher: its own bakes (auto_bake.rs).
        let mut auto_light = None;
        let mut auto_dense = None;
        if let (Density::Sparse(sparse), true) = (&density, scene.auto_bakes()) {
            auto_dense = cache.dense_copy(&density_id, sparse, shape);
            if bakes_light && bake_light == 0 {
                auto_light = Some(super::auto_bake::light_res(sparse, shape));
            }
            if let Some(grid) = &auto_dense {
                density = Density::Grid(grid.clone());
            }
        }
        let light_depth = bakes_light.then(|| {
            let res = auto_light.unwrap_or(bake_light);
            let light = LightBake { dir_to_light, light_steps: settings.light_steps, res };
            cache.light_depth(&density_id, bake_density, &density, shape, light)
        });
        let auto_report = super::auto_bake::describe(auto_dense.as_deref(), auto_light);

        // Every edit in the viewer rebuilds the scene: the grid is reused while
        // the density and the resolution stay the same.
        let majorant = match &density {
            Density::Constant(d) => Majorant::Uniform(ConstantMajorant::homogeneous(*d)),
            heterogeneous => {
                match cache.majorant(&density_id, bake_density, heterogeneous, shape, (settings.majorant_res, reach)) {
                    Some(grid) => Majorant::Grid(grid),
                    None => Majorant::Uniform(ConstantMajorant { max: crate::limits::MAX_DENSITY, min: 0.0 }),
                }
            }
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
                emission,
                density,
                majorant,
                majorant_scale,
                motion,
            },
            light: DirectionalLight { dir_to_light, irradiance },
            background,
            background_lights: scene.background_lights,
            settings,
            light_depth,
            density_report: vdb.map(|v| match &shown {
                Some(s) => {
                    format!(
                        "frame {} of {} to {}: {}{auto_report}",
                        s.frame, s.timeline.first, s.timeline.last, v.report
                    )
                }
                None => format!("{}{auto_report}", v.report),
            }),
            sparse_stats,
            velocity,
            shown_frame: shown,
            smoke,
        })
    }
}
