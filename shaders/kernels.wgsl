// Small kernels that evaluate the WGSL random numbers, phase function and noise
// on input buffers, so tests can compare them with the Rust versions value by
// value. The structs are in gpu_types.wgsl (see src/gpu/gpu_types.rs).

@group(0) @binding(0) var<storage, read> kernel_in: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> kernel_out: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> perm_table: array<u32, 256>;
@group(0) @binding(3) var<uniform> scene: SceneParams;
@group(0) @binding(4) var<storage, read> blue_noise_mask: array<u32>;

// in: (pixel index, frame, seed, stream id); out: numbers 0, 1, 7 and 123456 of
// that stream.
@compute @workgroup_size(KERNEL_WORKGROUP_SIZE, 1, 1)
fn rng_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&kernel_in) {
        return;
    }
    let q = kernel_in[id.x];
    let s = stream_key(pixel_key(q.x, q.y, q.z), q.w);
    kernel_out[id.x] = vec4<f32>(stream_get(s, 0u), stream_get(s, 1u), stream_get(s, 7u), stream_get(s, 123456u));
}

// in: (pixel index, x | y << 16, frame, seed); out: numbers 0 and 37 of
// STREAM_CAMERA and pair 0 of STREAM_PIXEL, by the sampler `SAMPLER` names.
@compute @workgroup_size(KERNEL_WORKGROUP_SIZE, 1, 1)
fn sampler_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&kernel_in) {
        return;
    }
    let q = kernel_in[id.x];
    let pixel = pixel_sampler(vec2<u32>(q.y & 0xFFFFu, q.y >> 16u), q.x, q.z, q.w);
    let cam = stream_key(pixel, STREAM_CAMERA);
    let uv = stream_get_2d(stream_key(pixel, STREAM_PIXEL), 0u);
    kernel_out[id.x] = vec4<f32>(stream_get(cam, 0u), stream_get(cam, 37u), uv.x, uv.y);
}

// in: (g, cos theta) as f32 bits; out.x: HG(g, cos theta).
@compute @workgroup_size(KERNEL_WORKGROUP_SIZE, 1, 1)
fn phase_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&kernel_in) {
        return;
    }
    let q = bitcast<vec4<f32>>(kernel_in[id.x]);
    kernel_out[id.x] = vec4<f32>(henyey_greenstein(q.x, q.y), 0.0, 0.0, 0.0);
}

// in: (ray_dir, g) as f32 bits; out.xyz: the HG sample for numbers 0 and 1 of
// stream (pixel index = thread index, frame 0, seed 0, stream 0).
@compute @workgroup_size(KERNEL_WORKGROUP_SIZE, 1, 1)
fn sample_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&kernel_in) {
        return;
    }
    let q = bitcast<vec4<f32>>(kernel_in[id.x]);
    let s = stream_key(pixel_key(id.x, 0u, 0u), 0u);
    kernel_out[id.x] = vec4<f32>(sample_henyey_greenstein(q.xyz, q.w, stream_get(s, 0u), stream_get(s, 1u)), 0.0);
}

// in: a point as f32 bits; out: (Perlin, fBm, noise density in a sphere, 0).
@compute @workgroup_size(KERNEL_WORKGROUP_SIZE, 1, 1)
fn noise_kernel(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&kernel_in) {
        return;
    }
    let p = bitcast<vec4<f32>>(kernel_in[id.x]).xyz;
    kernel_out[id.x] = vec4<f32>(perlin_3d(p), fbm(scene, p), noise_density(scene, false, p), 0.0);
}

