//! A [`RenderScene`] as the uniforms of `shaders/render_entry.wgsl`: camera, shape,
//! coefficients, light, settings, noise parameters and grid placements, in the
//! layout of [`SceneParams`] (see `gpu_types.rs`).

use super::gpu_types::{GridParams, SceneParams};
use crate::density::{Density, Grid};
use crate::medium::Majorant;
use crate::render_scene::RenderScene;
use crate::scene::Termination;
use crate::shape::Shape;

pub(crate) fn grid_params(g: &Grid) -> GridParams {
    let (min, max) = g.bounds();
    let res = g.resolution();
    GridParams {
        min: min.to_array(),
        res_x: res.x,
        max: max.to_array(),
        res_y: res.y,
        voxels_per_unit: g.voxels_per_unit().to_array(),
        res_z: res.z,
    }
}

/// The uniforms of `scene` at `width` x `height`.
pub fn scene_params(scene: &RenderScene, width: u32, height: u32) -> SceneParams {
    let c = &scene.camera;
    let m = &scene.medium;
    let s = &scene.settings;
    let (shape_a, shape_radius, shape_b) = match scene.shape {
        Shape::Sphere { center, radius } => (center, radius, center),
        Shape::Box { min, max } => (min, 0.0, max),
    };
    let mut p = SceneParams {
        eye: c.eye.to_array(),
        tan_half_fov_y: c.tan_half_fov_y,
        cam_right: c.world_from_camera.x_axis.to_array(),
        width,
        cam_up: c.world_from_camera.y_axis.to_array(),
        height,
        cam_forward: c.world_from_camera.z_axis.to_array(),
        seed: s.seed,
        shape_a: shape_a.to_array(),
        shape_radius,
        shape_b: shape_b.to_array(),
        steps: s.steps,
        sigma_a: m.sigma_a.to_array(),
        step_length: s.step_length.unwrap_or(0.0),
        sigma_s: m.sigma_s.to_array(),
        light_steps: s.light_steps,
        sigma_t: m.sigma_t.to_array(),
        g: m.phase.g(),
        emission: m.emission.as_ref().map_or(glam::Vec3::ZERO, |e| e.factor()).to_array(),
        density: 0.0,
        dir_to_light: scene.light.dir_to_light.to_array(),
        roulette_threshold: if s.termination == Termination::None { 0.0 } else { s.roulette_threshold },
        irradiance: scene.light.irradiance.to_array(),
        roulette_d: s.roulette_d,
        background: scene.background.to_array(),
        octave_a: s.octaves.a,
        octave_b: s.octaves.b,
        octave_c: s.octaves.c,
        ..SceneParams::default()
    };
    match &m.density {
        Density::Constant(d) => p.density = *d,
        Density::Noise(n) => {
            let d = n.desc();
            p.noise_octaves = d.octaves;
            p.noise_frequency = d.frequency as f32;
            p.noise_lacunarity = d.lacunarity as f32;
            p.noise_gain = d.gain as f32;
            p.noise_offset = d.offset as f32;
            p.noise_scale = d.scale as f32;
            p.noise_falloff_start = d.falloff_start as f32;
            p.noise_falloff_end = d.falloff_end as f32;
        }
        Density::Grid(g) => p.density_grid = grid_params(g),
        Density::Sparse(_) => {}
    }
    let layout = super::density_data::layout(&super::density_data::DensitySources::of(scene));
    p.sparse = layout.sparse;
    p.emission_grid = layout.emission;
    p.blackbody_offset = layout.table_offset;
    if let Some(crate::emission::Emission::Blackbody { scale, offset, table, .. }) = &m.emission {
        p.blackbody_entries_per_kelvin = (crate::blackbody::BlackbodyTable::ENTRIES - 1) as f32 / table.t_max_kelvin();
        p.temperature_scale = *scale;
        p.temperature_offset = *offset;
    }
    if let Some(l) = &scene.light_depth {
        p.light_depth = grid_params(l);
    }
    p.max_bounces = s.max_bounces;
    p.sigma_scale = m.sigma_bar_scale();
    match &m.majorant {
        Majorant::Uniform(c) => {
            p.majorant_max = c.max;
            p.majorant_min = c.min;
            // A heterogeneous medium always reads the grid: one cell over the bounds.
            let (min, max) = scene.shape.bounds();
            p.majorant = GridParams {
                min: min.to_array(),
                res_x: 1,
                max: max.to_array(),
                res_y: 1,
                voxels_per_unit: (1.0 / (max - min)).to_array(),
                res_z: 1,
            };
        }
        Majorant::Grid(g) => {
            let (min, max) = g.bounds_box();
            let res = g.resolution();
            p.majorant = GridParams {
                min: min.to_array(),
                res_x: res.x,
                max: max.to_array(),
                res_y: res.y,
                voxels_per_unit: g.cells_per_unit().to_array(),
                res_z: res.z,
            };
        }
    }
    p
}

/// The majorant cells to upload, (max, min) per cell: the grid's, or the one
/// cell of a uniform bound.
pub fn majorant_cells(scene: &RenderScene) -> Vec<[f32; 2]> {
    match &scene.medium.majorant {
        Majorant::Uniform(c) => vec![[c.max, c.min]],
        Majorant::Grid(g) => g.cells().to_vec(),
    }
}
