// The accumulated mean as display colours, written straight into the texture
// that egui shows (no copy to the CPU): the compare modes, exposure, tone map and
// sRGB encoding of src/display.rs (`shown_radiance`, `display_u8`), line for
// line. `resolve_denoised` shows the denoiser's output (src/gpu/denoise.rs)
// instead of the mean, the same way. The structs are in gpu_types.wgsl (see src/gpu/gpu_types.rs); the
// COMPARE_* and TONEMAP_* codes come from the generated prelude.

@group(0) @binding(0) var<uniform> display: DisplayParams;
@group(0) @binding(1) var<storage, read> accum: array<AccumPixel>;
@group(0) @binding(2) var<storage, read> reference: array<vec4<f32>>;
@group(0) @binding(3) var output: texture_storage_2d<rgba8unorm, write>;
@group(0) @binding(4) var<storage, read> denoised: array<vec4<f32>>;

fn is_nan(x: f32) -> bool {
    // By bits: a compiler may fold `x != x` to false.
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.0031308 {
        return 12.92 * linear;
    }
    return 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
}

fn display_channel(radiance: f32) -> f32 {
    var x = radiance * display.exposure_scale;
    x = select(max(x, 0.0), 0.0, is_nan(x));
    var mapped: f32;
    if display.tonemap == TONEMAP_REINHARD {
        mapped = select(x / (1.0 + x), 1.0, x > 3.4e38);
    } else {
        mapped = min(x, 1.0);
    }
    return srgb_encode(mapped);
}

// Stores `mean` (of pixel `index` at `id`) as shown by the compare mode.
fn store_shown(id: vec3<u32>, index: u32, mean: vec3<f32>) {
    var shown = mean;
    if display.has_reference == 1u {
        let r = reference[index].xyz;
        if display.compare == COMPARE_DIFFERENCE {
            shown = abs(mean - r) * display.difference_gain;
        } else if display.compare == COMPARE_SPLIT && id.x < display.width / 2u {
            shown = r;
        }
    }
    let c = vec3<f32>(display_channel(shown.x), display_channel(shown.y), display_channel(shown.z));
    textureStore(output, vec2<i32>(id.xy), vec4<f32>(c, 1.0));
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn resolve_display(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= display.width || id.y >= display.height {
        return;
    }
    let index = id.y * display.width + id.x;
    store_shown(id, index, accum_mean(accum[index], display.frames));
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn resolve_denoised(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= display.width || id.y >= display.height {
        return;
    }
    let index = id.y * display.width + id.x;
    store_shown(id, index, denoised[index].xyz);
}

// The raw mean on the left half, the denoised image on the right
// (`resolve_denoised_split`; the CPU's split of the denoised image against the
// raw mean, `display_rgba8` with CompareMode::Split).
@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn resolve_denoised_split(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= display.width || id.y >= display.height {
        return;
    }
    let index = id.y * display.width + id.x;
    var shown = denoised[index].xyz;
    if id.x < display.width / 2u {
        shown = accum_mean(accum[index], display.frames);
    }
    store_shown(id, index, shown);
}
