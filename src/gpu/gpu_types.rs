//! Every struct the GPU renderer shares with WGSL, in one place.
//!
//! How it works: each type is `#[repr(C)]` and `Pod`, laid out by hand to match
//! WGSL's uniform/storage layout rules (a `vec3<f32>` is 16-byte aligned and 12
//! bytes long, so it is always followed by one 4-byte scalar here). The
//! compile-time asserts below pin every size and the offset of every field, so a
//! change on one side that is not made on the other fails the build; the naga test
//! (`tests/gpu/shaders.rs`) checks the WGSL side against the same numbers.
//!
//! Keep in sync with `shaders/gpu_types.wgsl`: same struct names, same field names,
//! same order.

use bytemuck::{Pod, Zeroable};
use std::mem::{offset_of, size_of};

/// Placement and resolution of a voxel grid (density or baked light depth).
/// Keep in sync with `GridParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GridParams {
    /// Minimum corner of the box the grid fills (world).
    pub min: [f32; 3],
    /// Voxels along x.
    pub res_x: u32,
    /// Maximum corner (world).
    pub max: [f32; 3],
    /// Voxels along y.
    pub res_y: u32,
    /// res / (max - min) per axis.
    pub voxels_per_unit: [f32; 3],
    /// Voxels along z.
    pub res_z: u32,
}

/// Everything about the scene that stays fixed while frames accumulate.
/// Keep in sync with `SceneParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SceneParams {
    /// Camera position (world).
    pub eye: [f32; 3],
    /// tan(fov_y / 2).
    pub tan_half_fov_y: f32,
    /// Camera right axis, first column of `world_from_camera`.
    pub cam_right: [f32; 3],
    /// Image width in pixels.
    pub width: u32,
    /// Camera up axis, second column of `world_from_camera`.
    pub cam_up: [f32; 3],
    /// Image height in pixels.
    pub height: u32,
    /// Camera forward axis, third column of `world_from_camera`.
    pub cam_forward: [f32; 3],
    /// Random seed of the scene.
    pub seed: u32,
    /// Sphere centre, or box minimum corner (world).
    pub shape_a: [f32; 3],
    /// Sphere radius (unused for a box).
    pub shape_radius: f32,
    /// Box maximum corner (world; unused for a sphere).
    pub shape_b: [f32; 3],
    /// Subsegments per camera ray when `step_length` is 0.
    pub steps: u32,
    /// Absorption at density 1.
    pub sigma_a: [f32; 3],
    /// Subsegment length; 0 means "use `steps`".
    pub step_length: f32,
    /// Scattering at density 1.
    pub sigma_s: [f32; 3],
    /// Subsegments per marched light ray.
    pub light_steps: u32,
    /// sigma_a + sigma_s.
    pub sigma_t: [f32; 3],
    /// Henyey-Greenstein asymmetry.
    pub g: f32,
    /// Emitted radiance Le.
    pub emission: [f32; 3],
    /// Constant density (homogeneous media).
    pub density: f32,
    /// Unit vector toward the light (world).
    pub dir_to_light: [f32; 3],
    /// Transmittance threshold of termination.
    pub roulette_threshold: f32,
    /// Light irradiance.
    pub irradiance: [f32; 3],
    /// Roulette factor d >= 1.
    pub roulette_d: f32,
    /// Radiance behind the volume.
    pub background: [f32; 3],
    /// Octaves of the noise's fBm.
    pub noise_octaves: u32,
    /// Noise: base frequency, lacunarity, gain, offset.
    pub noise_frequency: f32,
    /// Frequency multiplier per octave.
    pub noise_lacunarity: f32,
    /// Amplitude multiplier per octave.
    pub noise_gain: f32,
    /// Added to the fBm before the clamp at 0.
    pub noise_offset: f32,
    /// Density scale of the noise.
    pub noise_scale: f32,
    /// Normalised radius where the falloff starts.
    pub noise_falloff_start: f32,
    /// Normalised radius where the density reaches 0.
    pub noise_falloff_end: f32,
    /// Padding to 16 bytes.
    pub _pad0: u32,
    /// The density grid.
    pub density_grid: GridParams,
    /// The baked light depth (optical depth toward the light per unit sigma_t).
    pub light_depth: GridParams,
    /// Placement and resolution of the majorant grid (`voxels_per_unit` holds
    /// its cells per unit; heterogeneous media only).
    pub majorant: GridParams,
    /// Scattering events per path (volpath).
    pub max_bounces: u32,
    /// What a majorant density is multiplied by to give a sampling density:
    /// max channel of sigma_t times `render.majorant_scale`.
    pub sigma_scale: f32,
    /// Upper density bound of a homogeneous medium (its density).
    pub majorant_max: f32,
    /// Lower density bound of a homogeneous medium (its density).
    pub majorant_min: f32,
    /// The sparse density grid (`DENSITY_KIND` 3).
    pub sparse: SparseParams,
    /// The emission's grid (`EMISSION_KIND` 1 and 2).
    pub emission_grid: SparseParams,
    /// Where the blackbody table starts in the density buffer (`[r, g, b, 0]`
    /// per entry).
    pub blackbody_offset: u32,
    /// Table entries per kelvin: (entries - 1) / t_max.
    pub blackbody_entries_per_kelvin: f32,
    /// Kelvin per unit of the temperature grid.
    pub temperature_scale: f32,
    /// Subtracted from the temperature grid's value before the scale.
    pub temperature_offset: f32,
    /// The ray marcher's octaves (`OCTAVES` > 1): sigma_s scale per octave.
    pub octave_a: f32,
    /// Scale per octave of the extinction toward the light.
    pub octave_b: f32,
    /// g scale per octave.
    pub octave_c: f32,
    /// Padding to 16 bytes.
    pub _pad_octaves: u32,
}

/// A sparse brick grid in the density buffer (src/density/sparse/mod.rs):
/// index coordinates `(dot(index_row_x, p), dot(index_row_y, p),
/// dot(index_row_z, p)) + index_offset` (the rows of the world-to-index
/// matrix: any turn of the grid), a top table of chunk numbers, chunks of 4096
/// brick numbers, bricks of 512 values, each at its offset (in 4-byte words) in
/// the buffer.
/// Keep in sync with `SparseParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SparseParams {
    /// Row x of the world-to-index matrix (1 / voxel size on the diagonal of
    /// an unturned grid).
    pub index_row_x: [f32; 3],
    /// The value outside the bricks.
    pub background: f32,
    /// Row y of the world-to-index matrix.
    pub index_row_y: [f32; 3],
    /// Offset of the top table.
    pub top_offset: u32,
    /// Row z of the world-to-index matrix.
    pub index_row_z: [f32; 3],
    /// Offset of the chunk table.
    pub chunk_offset: u32,
    /// Index coordinates of the world origin (-translation / voxel size
    /// unturned).
    pub index_offset: [f32; 3],
    /// Offset of the bricks.
    pub brick_offset: u32,
    /// Chunk coordinates of the top table's first entry.
    pub chunk_origin: [i32; 3],
    /// Padding to 16 bytes.
    pub _pad0: u32,
    /// Top-table size in chunks.
    pub chunk_dims: [u32; 3],
    /// Padding to 16 bytes.
    pub _pad1: u32,
}

/// Motion blur (`render.shutter` > 0, the `MOTION` constant): the velocity's
/// three component grids in the density buffer (each stored plus `offset`),
/// the grid-to-world matrix's columns, and the shutter in seconds
/// (src/medium/motion.rs, src/density/velocity.rs). Zeroed without motion.
/// Keep in sync with `MotionParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct MotionParams {
    /// Component x of the velocity.
    pub velocity_x: SparseParams,
    /// Component y.
    pub velocity_y: SparseParams,
    /// Component z.
    pub velocity_z: SparseParams,
    /// First column of the grid-to-world matrix of the vectors.
    pub linear_x: [f32; 3],
    /// Added to every stored component (`VelocityField` stores v + offset >= 0).
    pub offset: f32,
    /// Second column.
    pub linear_y: [f32; 3],
    /// The shutter's length in seconds (`Motion::shutter_secs`).
    pub shutter_secs: f32,
    /// Third column.
    pub linear_z: [f32; 3],
    /// Padding to 16 bytes.
    pub _pad0: u32,
}

/// What changes every frame.
/// Keep in sync with `FrameParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FrameParams {
    /// Index of the frame being rendered (0 for the first), which keys the RNG.
    pub frame: u32,
    /// Padding to 16 bytes (three scalars: a `vec3<u32>` would be 16-byte aligned).
    /// Always 0: the Kahan step of shaders/render_entry.wgsl reads it as a value the
    /// compiler cannot know, so that it cannot fold the compensation away.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

/// How the accumulated mean is turned into display colours.
/// Keep in sync with `DisplayParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DisplayParams {
    /// 2^exposure.
    pub exposure_scale: f32,
    /// `Tonemap::wgsl_code` (`TONEMAP_*` in the WGSL prelude).
    pub tonemap: u32,
    /// `display::CompareMode::code` (`COMPARE_*` in the WGSL prelude).
    pub compare: u32,
    /// Gain of the difference view.
    pub difference_gain: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Frames accumulated (the divisor of the mean).
    pub frames: u32,
    /// 1 when a reference image of the same size is bound.
    pub has_reference: u32,
}

/// One pass of the denoiser (`shaders/denoise.wgsl`, src/gpu/denoise.rs).
/// Keep in sync with `DenoiseParams` in shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DenoiseParams {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Frames accumulated (the divisor of the mean).
    pub frames: u32,
    /// Spacing of the a-trous taps in pixels: 2^pass.
    pub step_px: u32,
    /// 1 / strength^2 of the range weight.
    pub inv_strength_sq: f32,
    /// Padding to 16 bytes.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

/// One pixel of the accumulation buffer: a compensated (Kahan) f32 sum, so that
/// the mean of a million frames loses no more than an f32 can show, and the sum of
/// squares for the noise estimate. Keep in sync with `AccumPixel` in
/// shaders/gpu_types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AccumPixel {
    /// Running sum of the samples (rgb, w unused).
    pub sum: [f32; 4],
    /// Kahan compensation: the low-order part lost from `sum`, negated.
    pub compensation: [f32; 4],
    /// Running sum of the squared samples.
    pub sum_sq: [f32; 4],
}

const _: () = {
    assert!(size_of::<GridParams>() == 48);
    assert!(offset_of!(GridParams, res_x) == 12);
    assert!(offset_of!(GridParams, max) == 16);
    assert!(offset_of!(GridParams, voxels_per_unit) == 32);
    assert!(offset_of!(GridParams, res_z) == 44);

    assert!(offset_of!(SceneParams, tan_half_fov_y) == 12);
    assert!(offset_of!(SceneParams, cam_right) == 16);
    assert!(offset_of!(SceneParams, width) == 28);
    assert!(offset_of!(SceneParams, cam_up) == 32);
    assert!(offset_of!(SceneParams, height) == 44);
    assert!(offset_of!(SceneParams, cam_forward) == 48);
    assert!(offset_of!(SceneParams, seed) == 60);
    assert!(offset_of!(SceneParams, shape_a) == 64);
    assert!(offset_of!(SceneParams, shape_radius) == 76);
    assert!(offset_of!(SceneParams, shape_b) == 80);
    assert!(offset_of!(SceneParams, steps) == 92);
    assert!(offset_of!(SceneParams, sigma_a) == 96);
    assert!(offset_of!(SceneParams, step_length) == 108);
    assert!(offset_of!(SceneParams, sigma_s) == 112);
    assert!(offset_of!(SceneParams, light_steps) == 124);
    assert!(offset_of!(SceneParams, sigma_t) == 128);
    assert!(offset_of!(SceneParams, g) == 140);
    assert!(offset_of!(SceneParams, emission) == 144);
    assert!(offset_of!(SceneParams, density) == 156);
    assert!(offset_of!(SceneParams, dir_to_light) == 160);
    assert!(offset_of!(SceneParams, roulette_threshold) == 172);
    assert!(offset_of!(SceneParams, irradiance) == 176);
    assert!(offset_of!(SceneParams, roulette_d) == 188);
    assert!(offset_of!(SceneParams, background) == 192);
    assert!(offset_of!(SceneParams, noise_octaves) == 204);
    assert!(offset_of!(SceneParams, noise_frequency) == 208);
    assert!(offset_of!(SceneParams, noise_offset) == 220);
    assert!(offset_of!(SceneParams, noise_scale) == 224);
    assert!(offset_of!(SceneParams, noise_falloff_end) == 232);
    assert!(offset_of!(SceneParams, density_grid) == 240);
    assert!(offset_of!(SceneParams, light_depth) == 288);
    assert!(offset_of!(SceneParams, majorant) == 336);
    assert!(offset_of!(SceneParams, max_bounces) == 384);
    assert!(offset_of!(SceneParams, majorant_min) == 396);
    assert!(offset_of!(SceneParams, sparse) == 400);
    assert!(offset_of!(SceneParams, emission_grid) == 496);
    assert!(offset_of!(SceneParams, blackbody_offset) == 592);
    assert!(offset_of!(SceneParams, temperature_offset) == 604);
    assert!(offset_of!(SceneParams, octave_a) == 608);
    assert!(offset_of!(SceneParams, octave_c) == 616);
    assert!(size_of::<SceneParams>() == 624);
    assert!(size_of::<SparseParams>() == 96);
    assert!(offset_of!(SparseParams, index_offset) == 48);
    assert!(offset_of!(SparseParams, chunk_origin) == 64);
    assert!(offset_of!(SparseParams, chunk_dims) == 80);
    assert!(size_of::<MotionParams>() == 336);
    assert!(offset_of!(MotionParams, linear_x) == 288);
    assert!(offset_of!(MotionParams, shutter_secs) == 316);

    assert!(size_of::<FrameParams>() == 16);
    assert!(size_of::<DisplayParams>() == 32);
    assert!(offset_of!(DisplayParams, width) == 16);
    assert!(offset_of!(DisplayParams, has_reference) == 28);
    assert!(size_of::<DenoiseParams>() == 32);
    assert!(offset_of!(DenoiseParams, step_px) == 12);
    assert!(offset_of!(DenoiseParams, inv_strength_sq) == 16);
    assert!(size_of::<AccumPixel>() == 48);
    assert!(offset_of!(AccumPixel, compensation) == 16);
    assert!(offset_of!(AccumPixel, sum_sq) == 32);
};

/// Sizes of the shared structs, which the naga test compares with the WGSL side.
pub const SHARED_STRUCT_SIZES: [(&str, usize); 8] = [
    ("GridParams", size_of::<GridParams>()),
    ("SparseParams", size_of::<SparseParams>()),
    ("SceneParams", size_of::<SceneParams>()),
    ("MotionParams", size_of::<MotionParams>()),
    ("FrameParams", size_of::<FrameParams>()),
    ("DisplayParams", size_of::<DisplayParams>()),
    ("DenoiseParams", size_of::<DenoiseParams>()),
    ("AccumPixel", size_of::<AccumPixel>()),
];

macro_rules! field_offsets {
    ($($ty:ident { $($field:ident),* $(,)? })*) => {
        /// (struct, field, byte offset) of every field of every shared struct, in
        /// declaration order: the naga test checks that WGSL has the same fields,
        /// with the same names, in the same order, at the same offsets.
        pub const FIELD_OFFSETS: &[(&str, &str, usize)] = &[
            $($((stringify!($ty), stringify!($field), offset_of!($ty, $field)),)*)*
        ];
    };
}

field_offsets! {
    GridParams { min, res_x, max, res_y, voxels_per_unit, res_z }
    SceneParams {
        eye, tan_half_fov_y, cam_right, width, cam_up, height, cam_forward, seed, shape_a, shape_radius, shape_b,
        steps, sigma_a, step_length, sigma_s, light_steps, sigma_t, g, emission, density, dir_to_light,
        roulette_threshold, irradiance, roulette_d, background, noise_octaves, noise_frequency, noise_lacunarity,
        noise_gain, noise_offset, noise_scale, noise_falloff_start, noise_falloff_end, _pad0, density_grid,
        light_depth, majorant, max_bounces, sigma_scale, majorant_max, majorant_min, sparse, emission_grid,
        blackbody_offset, blackbody_entries_per_kelvin, temperature_scale, temperature_offset, octave_a, octave_b,
        octave_c, _pad_octaves,
    }
    SparseParams {
        index_row_x, background, index_row_y, top_offset, index_row_z, chunk_offset, index_offset, brick_offset,
        chunk_origin, _pad0, chunk_dims, _pad1
    }
    MotionParams { velocity_x, velocity_y, velocity_z, linear_x, offset, linear_y, shutter_secs, linear_z, _pad0 }
    FrameParams { frame, _pad0, _pad1, _pad2 }
    DisplayParams { exposure_scale, tonemap, compare, difference_gain, width, height, frames, has_reference }
    DenoiseParams { width, height, frames, step_px, inv_strength_sq, _pad0, _pad1, _pad2 }
    AccumPixel { sum, compensation, sum_sq }
}
