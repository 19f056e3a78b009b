// Counter-based random numbers and the samplers, bit for bit those of
// src/rng.rs and src/rng/sobol.rs: a PCG hash of (pixel, frame, seed) keys a
// pixel, a stream id keys a stream, an index picks a dimension; the sampler
// (`SAMPLER`, see SamplerKind in rng.rs) turns the dimension into a number.
// Volpath's streams (`path_stream`) are read in order through a `Cursor`.
// u32 arithmetic wraps in WGSL exactly as `wrapping_mul`/`wrapping_add`.

// The stream ids (STREAM_PIXEL, STREAM_CAMERA, ...) and the salts come from the
// generated prelude, written from src/rng.rs. The entry-point file declares
// `blue_noise_mask` (the ranks of src/rng/blue_noise.rs, row-major).

// SAMPLER_INDEPENDENT, SAMPLER_SOBOL or SAMPLER_BLUE_NOISE (src/gpu/wgsl_code.rs).
override SAMPLER: u32 = 0u;

// What the sobol and blue-noise samplers index by: set once per invocation by
// `pixel_sampler`, read by `stream_get`.
var<private> rng_frame: u32;
var<private> rng_frame_reversed: u32;
var<private> rng_pixel: vec2<u32>;

fn pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// The top 24 bits as a float in [0, 1): exact in f32.
fn unit_f32(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}

// The independent sampler's pixel key (PixelSampler::new).
fn pixel_key(pixel_index: u32, frame: u32, seed: u32) -> u32 {
    return pcg_hash(pixel_index ^ pcg_hash(frame ^ pcg_hash(seed)));
}

// PixelSampler::for_pixel: the key, and the frame and pixel the stratified
// samplers read.
fn pixel_sampler(xy: vec2<u32>, pixel_index: u32, frame: u32, seed: u32) -> u32 {
    rng_frame = frame;
    rng_frame_reversed = reverseBits(frame);
    rng_pixel = xy;
    switch SAMPLER {
        case SAMPLER_SOBOL: { return pcg_hash(pixel_index ^ pcg_hash(seed ^ SOBOL_SALT)); }
        case SAMPLER_BLUE_NOISE: { return pcg_hash(seed ^ BLUE_NOISE_SALT); }
        default: { return pixel_key(pixel_index, frame, seed); }
    }
}

fn stream_key(pixel: u32, id: u32) -> u32 {
    return pcg_hash(pixel ^ pcg_hash(id));
}

// sobol.rs: laine_karras_permutation, nested_uniform_scramble, sobol_1.
fn laine_karras_permutation(x_in: u32, seed: u32) -> u32 {
    var x = x_in + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    return reverseBits(laine_karras_permutation(reverseBits(x), seed));
}

fn sobol_1(index_in: u32) -> u32 {
    var index = index_in;
    var v = 1u << 31u;
    var x = 0u;
    while index != 0u {
        if (index & 1u) != 0u {
            x ^= v;
        }
        index >>= 1u;
        v ^= v >> 1u;
    }
    return x;
}

// sobol.rs: scrambled_1d_reversed (two bit reversals fewer than the definition).
fn scrambled_1d_reversed(index_reversed: u32, seed: u32) -> u32 {
    let scramble = pcg_hash(seed);
    let shuffled = reverseBits(laine_karras_permutation(index_reversed, seed));
    return reverseBits(laine_karras_permutation(shuffled, scramble));
}

fn scrambled_2d(index: u32, seed: u32) -> vec2<u32> {
    let sx = pcg_hash(seed);
    let sy = pcg_hash(sx);
    let i = nested_uniform_scramble(index, seed);
    return vec2<u32>(nested_uniform_scramble(reverseBits(i), sx), nested_uniform_scramble(sobol_1(i), sy));
}

// rng.rs: blue_noise_value.
fn blue_noise_value(xy: vec2<u32>, frame_reversed: u32, dim: u32) -> u32 {
    let offset = pcg_hash(dim ^ BLUE_NOISE_OFFSET_SALT);
    let wrap = (1u << BLUE_NOISE_LOG2) - 1u;
    let mx = (xy.x + offset) & wrap;
    let my = (xy.y + (offset >> BLUE_NOISE_LOG2)) & wrap;
    let rank = blue_noise_mask[(my << BLUE_NOISE_LOG2) | mx];
    return (rank << (32u - 2u * BLUE_NOISE_LOG2)) + scrambled_1d_reversed(frame_reversed, dim);
}

fn stream_dimension(stream: u32, index: u32) -> u32 {
    return pcg_hash(stream + index * 0x9E3779B9u);
}

// Stream::get.
fn stream_get(stream: u32, index: u32) -> f32 {
    let dim = stream_dimension(stream, index);
    switch SAMPLER {
        case SAMPLER_SOBOL: { return unit_f32(scrambled_1d_reversed(rng_frame_reversed, dim)); }
        case SAMPLER_BLUE_NOISE: { return unit_f32(blue_noise_value(rng_pixel, rng_frame_reversed, dim)); }
        default: { return unit_f32(dim); }
    }
}

// Stream::get_2d.
fn stream_get_2d(stream: u32, pair: u32) -> vec2<f32> {
    if SAMPLER == SAMPLER_SOBOL {
        let p = scrambled_2d(rng_frame, stream_dimension(stream, 2u * pair));
        return vec2<f32>(unit_f32(p.x), unit_f32(p.y));
    }
    return vec2<f32>(stream_get(stream, 2u * pair), stream_get(stream, 2u * pair + 1u));
}

// src/rng.rs `path_stream`: the stream of purpose `kind` (PATH_FLIGHT, ...) of
// path segment `bounce`.
fn path_stream(bounce: u32, kind: u32) -> u32 {
    return STREAM_PATH_BASE + bounce * PATH_STREAMS + kind;
}

// A stream read in order (src/rng.rs `Cursor`); `Cursor::next` is `cursor_next()`.
struct Cursor {
    // The stream's key (`stream_key()`): Rust's `Stream`.
    stream: u32,
    index: u32,
}

fn cursor_next(c: ptr<function, Cursor>) -> f32 {
    let v = stream_get((*c).stream, (*c).index);
    (*c).index += 1u;
    return v;
}
