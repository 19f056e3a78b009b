// Structs shared with the CPU side: see src/gpu/gpu_types.rs, which pins their
// sizes and field offsets. Same names, same fields, same order.

// Placement and resolution of a voxel grid (see gpu_types.rs).
struct GridParams {
    min: vec3<f32>,
    res_x: u32,
    max: vec3<f32>,
    res_y: u32,
    voxels_per_unit: vec3<f32>,
    res_z: u32,
}

// The scene, fixed while frames accumulate (see gpu_types.rs).
struct SceneParams {
    eye: vec3<f32>,
    tan_half_fov_y: f32,
    cam_right: vec3<f32>,
    width: u32,
    cam_up: vec3<f32>,
    height: u32,
    cam_forward: vec3<f32>,
    seed: u32,
    shape_a: vec3<f32>,
    shape_radius: f32,
    shape_b: vec3<f32>,
    steps: u32,
    sigma_a: vec3<f32>,
    step_length: f32,
    sigma_s: vec3<f32>,
    light_steps: u32,
    sigma_t: vec3<f32>,
    g: f32,
    emission: vec3<f32>,
    density: f32,
    dir_to_light: vec3<f32>,
    roulette_threshold: f32,
    irradiance: vec3<f32>,
    roulette_d: f32,
    background: vec3<f32>,
    noise_octaves: u32,
    noise_frequency: f32,
    noise_lacunarity: f32,
    noise_gain: f32,
    noise_offset: f32,
    noise_scale: f32,
    noise_falloff_start: f32,
    noise_falloff_end: f32,
    _pad0: u32,
    density_grid: GridParams,
    light_depth: GridParams,
    majorant: GridParams,
    max_bounces: u32,
    sigma_scale: f32,
    majorant_max: f32,
    majorant_min: f32,
    sparse: SparseParams,
    emission_grid: SparseParams,
    blackbody_offset: u32,
    blackbody_entries_per_kelvin: f32,
    temperature_scale: f32,
    temperature_offset: f32,
    octave_a: f32,
    octave_b: f32,
    octave_c: f32,
    _pad_octaves: u32,
}

// A sparse brick grid in the density buffer (see gpu_types.rs).
struct SparseParams {
    index_row_x: vec3<f32>,
    background: f32,
    index_row_y: vec3<f32>,
    top_offset: u32,
    index_row_z: vec3<f32>,
    chunk_offset: u32,
    index_offset: vec3<f32>,
    brick_offset: u32,
    chunk_origin: vec3<i32>,
    _pad0: u32,
    chunk_dims: vec3<u32>,
    _pad1: u32,
}

// Motion blur's velocity and shutter (see gpu_types.rs).
struct MotionParams {
    velocity_x: SparseParams,
    velocity_y: SparseParams,
    velocity_z: SparseParams,
    linear_x: vec3<f32>,
    offset: f32,
    linear_y: vec3<f32>,
    shutter_secs: f32,
    linear_z: vec3<f32>,
    _pad0: u32,
}

// What changes every frame (see gpu_types.rs).
struct FrameParams {
    frame: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Display mapping of the accumulated mean (see gpu_types.rs).
struct DisplayParams {
    exposure_scale: f32,
    tonemap: u32,
    compare: u32,
    difference_gain: f32,
    width: u32,
    height: u32,
    frames: u32,
    has_reference: u32,
}

// One pass of the denoiser (see gpu_types.rs).
struct DenoiseParams {
    width: u32,
    height: u32,
    frames: u32,
    step_px: u32,
    inv_strength_sq: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// One pixel of the accumulation: Kahan-compensated sum and sum of squares
// (see gpu_types.rs).
struct AccumPixel {
    sum: vec4<f32>,
    compensation: vec4<f32>,
    sum_sq: vec4<f32>,
}

// The mean of a pixel's `frames` samples, its compensated sum over the count
// (0 before the first frame): Accumulator::mean, for every pass that reads the
// accumulation (the display and the denoiser).
fn accum_mean(a: AccumPixel, frames: u32) -> vec3<f32> {
    if frames == 0u {
        return vec3<f32>(0.0);
    }
    return (a.sum.xyz - a.compensation.xyz) / f32(frames);
}
