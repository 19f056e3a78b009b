// Counter-based random numbers, bit for bit those of src/rng.rs: a PCG hash of
// (pixel, frame, seed) keys a pixel, a stream id keys a stream, an index picks a
// number. u32 arithmetic wraps in WGSL exactly as `wrapping_mul`/`wrapping_add`.

// The stream ids (STREAM_PIXEL, STREAM_CAMERA, STREAM_ROULETTE, STREAM_LIGHT_BASE)
// come from the generated prelude, written from src/rng.rs.

fn pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// The top 24 bits as a float in [0, 1): exact in f32.
fn unit_f32(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}

fn pixel_key(pixel_index: u32, frame: u32, seed: u32) -> u32 {
    return pcg_hash(pixel_index ^ pcg_hash(frame ^ pcg_hash(seed)));
}

fn stream_key(pixel: u32, id: u32) -> u32 {
    return pcg_hash(pixel ^ pcg_hash(id));
}

fn stream_get(stream: u32, index: u32) -> f32 {
    return unit_f32(pcg_hash(stream + index * 0x9E3779B9u));
}
