// The progressive renderer's entry point and bindings: one camera ray per pixel
// per frame through the integrator the features name, added into the accumulation
// buffer. Mirrors src/backend/cpu.rs (`camera_sample`, `render_pixel`: the point
// in the pixel, the camera ray, `integrator::trace`) and the bind group of
// src/gpu/renderer.rs; the structs are in gpu_types.wgsl (src/gpu/gpu_types.rs).
//
// How it works: the render module is the prelude and the pieces of
// src/gpu/shaders.rs, one per Rust module (integrator/ray_march.wgsl,
// integrator/volpath.wgsl, medium/, density/, ...), then this file. WGSL has no
// includes, but module-scope declarations may be used before they appear, so the
// pieces read the bindings declared here (`scene`, `perm_table`, `majorant_data`,
// ...) and the density buffer through the accessors below (`grid_fetch`,
// `sparse_value`, `sparse_index`). The pipeline constants are in
// integrator/features.wgsl.

@group(0) @binding(0) var<uniform> scene: SceneParams;
@group(0) @binding(1) var<uniform> frame_params: FrameParams;
@group(0) @binding(2) var<storage, read_write> accum: array<AccumPixel>;
@group(0) @binding(3) var<storage, read> density_data: array<f32>;
@group(0) @binding(4) var<storage, read> light_depth_data: array<f32>;
@group(0) @binding(5) var<storage, read> perm_table: array<u32, 256>;
// (max, min) density per majorant cell, x fastest (medium/dda.wgsl).
@group(0) @binding(6) var<storage, read> majorant_data: array<vec2<f32>>;
// The blue-noise mask's ranks (src/rng/blue_noise.rs), read by rng.wgsl.
@group(0) @binding(7) var<storage, read> blue_noise_mask: array<u32>;
// The density buffer again, as words: the sparse grids' tables (density/sparse.wgsl).
@group(0) @binding(8) var<storage, read> density_words: array<u32>;
// volpath's contributions by scattering order, with ORDERS (integrator/orders.wgsl);
// a placeholder of 4 words without.
@group(0) @binding(9) var<storage, read_write> order_layers: array<f32>;
// Motion blur's velocity and shutter, with MOTION (medium/medium.wgsl).
@group(0) @binding(10) var<uniform> motion: MotionParams;

// density/grid.wgsl's buffers: 0 the density, 1 the baked light depth.
fn grid_fetch(which: u32, index: u32) -> f32 {
    if which == 0u {
        return density_data[index];
    }
    return light_depth_data[index];
}

// density/sparse.wgsl's two views of the density buffer.
fn sparse_value(index: u32) -> f32 {
    return density_data[index];
}

fn sparse_index(index: u32) -> u32 {
    return density_words[index];
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn render_frame(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= scene.width || id.y >= scene.height {
        return;
    }
    let index = id.y * scene.width + id.x;
    let pixel = pixel_sampler(id.xy, index, frame_params.frame, scene.seed);
    order_pixel = index;
    var u = 0.5;
    var v = 0.5;
    if PIXEL_JITTER {
        let uv = stream_get_2d(stream_key(pixel, STREAM_PIXEL), 0u);
        u = uv.x;
        v = uv.y;
    }
    let ray = camera_ray(f32(id.x) + u, f32(id.y) + v);
    if MOTION {
        dt_secs = sample_time(pixel);
    }
    // integrator::trace: the integrator the features name.
    var radiance: vec3<f32>;
    if VOLPATH {
        radiance = volpath_trace(ray, pixel);
    } else {
        radiance = ray_march_trace(ray, pixel);
    }
    // Kahan summation: `compensation` carries what the f32 sum rounded away. A
    // compiler that reassociates floats (lavapipe's LLVM does) folds
    // (t - sum) - y to 0, since t = sum + y; routing t through a select on a
    // uniform it cannot know (`_pad0` is always 0) keeps the subtraction real.
    let a = accum[index];
    let sample = vec4<f32>(radiance, 0.0);
    let y = sample - a.compensation;
    let t = a.sum + y;
    let t_opaque = select(t, y, frame_params._pad0 != 0u);
    accum[index] = AccumPixel(t, (t_opaque - a.sum) - y, a.sum_sq + sample * sample);
}
