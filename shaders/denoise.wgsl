// The denoiser of src/denoise/ (atrous.rs for the passes, mod.rs for their
// order) line for line, with the same names: `denoise_load` turns the
// accumulation into mean and variance of the mean (Accumulator::mean and
// Accumulator::variance_of_mean), then each pass runs `prefilter_variance`
// (prefilter_variance_at) and `atrous_step` (atrous_at), ping-ponging between
// buffers (src/gpu/denoise.rs). DenoiseParams is in gpu_types.wgsl.

const B3_TAPS = array<f32, 5>(1.0 / 16.0, 0.25, 0.375, 0.25, 1.0 / 16.0);
const PREFILTER_TAPS = array<f32, 3>(0.25, 0.5, 0.25);
const EXACT_RELATIVE_ERROR: f32 = 1e-3;
// f32::MIN_POSITIVE, the smallest normal f32.
const F32_MIN_POSITIVE: f32 = 1.17549435e-38;

@group(0) @binding(0) var<uniform> params: DenoiseParams;
@group(0) @binding(1) var<storage, read> accum: array<AccumPixel>;
@group(0) @binding(2) var<storage, read> colour_in: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> variance_in: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> variance_filtered_in: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> colour_out: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> variance_out: array<vec4<f32>>;

fn denoise_is_nan(x: f32) -> bool {
    // By bits: a compiler may fold `x != x` to false.
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

fn is_exact(colour: vec3<f32>, variance: vec3<f32>) -> bool {
    let limit = abs(colour) * EXACT_RELATIVE_ERROR;
    return all(variance <= limit * limit);
}

fn prefilter_variance_at(x: u32, y: u32) -> vec3<f32> {
    // Local copies: a runtime index into a `const` array is not portable.
    var taps = PREFILTER_TAPS;
    var sum = vec3<f32>(0.0);
    var weight_sum = 0.0;
    for (var ty = 0; ty < 3; ty++) {
        let qy = i32(y) + ty - 1;
        if qy < 0 || qy >= i32(params.height) {
            continue;
        }
        for (var tx = 0; tx < 3; tx++) {
            let qx = i32(x) + tx - 1;
            if qx < 0 || qx >= i32(params.width) {
                continue;
            }
            let w = taps[tx] * taps[ty];
            sum += w * variance_in[u32(qy) * params.width + u32(qx)].xyz;
            weight_sum += w;
        }
    }
    return sum / weight_sum;
}

fn range_weight(c_p: vec3<f32>, c_q: vec3<f32>, v_p: vec3<f32>, v_q: vec3<f32>, inv_strength_sq: f32) -> f32 {
    let d = c_q - c_p;
    let variance_sum = dot(v_p + v_q, vec3<f32>(1.0));
    let distance_sq = dot(d, d) / max(variance_sum, F32_MIN_POSITIVE);
    return exp(-distance_sq * inv_strength_sq);
}

struct Filtered {
    colour: vec3<f32>,
    variance: vec3<f32>,
}

fn atrous_at(x: u32, y: u32, step_px: u32, inv_strength_sq: f32) -> Filtered {
    let index = y * params.width + x;
    let c_p = colour_in[index].xyz;
    let v_p = variance_in[index].xyz;
    if is_exact(c_p, v_p) {
        return Filtered(c_p, v_p);
    }
    let vf_p = variance_filtered_in[index].xyz;
    var taps = B3_TAPS;
    var colour_sum = vec3<f32>(0.0);
    var variance_sum = vec3<f32>(0.0);
    var weight_sum = 0.0;
    for (var ty = 0; ty < 5; ty++) {
        let qy = i32(y) + (ty - 2) * i32(step_px);
        if qy < 0 || qy >= i32(params.height) {
            continue;
        }
        for (var tx = 0; tx < 5; tx++) {
            let qx = i32(x) + (tx - 2) * i32(step_px);
            if qx < 0 || qx >= i32(params.width) {
                continue;
            }
            let q = u32(qy) * params.width + u32(qx);
            let c_q = colour_in[q].xyz;
            let v_q = variance_in[q].xyz;
            if is_exact(c_q, v_q) {
                continue;
            }
            let w = taps[tx] * taps[ty] * range_weight(c_p, c_q, vf_p, variance_filtered_in[q].xyz, inv_strength_sq);
            if denoise_is_nan(w) || w == 0.0 {
                continue;
            }
            colour_sum += w * c_q;
            variance_sum += w * w * v_q;
            weight_sum += w;
        }
    }
    if weight_sum == 0.0 {
        return Filtered(c_p, v_p);
    }
    return Filtered(colour_sum / weight_sum, variance_sum / (weight_sum * weight_sum));
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn denoise_load(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    let index = id.y * params.width + id.x;
    let a = accum[index];
    let mean = accum_mean(a, params.frames);
    var variance = vec3<f32>(0.0);
    if params.frames >= 2u {
        let n = f32(params.frames);
        variance = max((a.sum_sq.xyz / n - mean * mean) * (n / (n - 1.0)), vec3<f32>(0.0)) / n;
    }
    colour_out[index] = vec4<f32>(mean, 0.0);
    variance_out[index] = vec4<f32>(variance, 0.0);
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn prefilter_variance(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    variance_out[id.y * params.width + id.x] = vec4<f32>(prefilter_variance_at(id.x, id.y), 0.0);
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn atrous_step(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    let f = atrous_at(id.x, id.y, params.step_px, params.inv_strength_sq);
    let index = id.y * params.width + id.x;
    colour_out[index] = vec4<f32>(f.colour, 0.0);
    variance_out[index] = vec4<f32>(f.variance, 0.0);
}
