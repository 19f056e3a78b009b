// Improved Perlin noise and its fBm, as the `noise` crate (0.9) computes
// `Perlin::get` and src/density/noise.rs sums it: the same 256-entry permutation
// (uploaded from `PermutationTable::new(seed)`), the same 12 gradients picked by
// the low 4 bits of the hash, the same quintic fade and the crate's corner rule
// (coordinates <= 0 truncate and subtract one). The CPU works in f64, this in
// f32: the two agree to float rounding (about 1e-6 at the frequencies scenes use).
//
// The entry-point file (render_entry.wgsl, kernels.wgsl) declares
// `perm_table: array<u32, 256>`.

// 2 / sqrt(3): scales the interpolated gradients to [-1, 1].
const PERLIN_SCALE: f32 = 1.1547005383792515;

fn perm(i: i32) -> i32 {
    return i32(perm_table[u32(i & 255)]);
}

fn perlin_hash(c: vec3<i32>) -> i32 {
    return perm(perm(perm(c.x) ^ (c.y & 255)) ^ (c.z & 255));
}

fn perlin_gradient(h: i32, p: vec3<f32>) -> f32 {
    switch h & 15 {
        case 0, 12: { return p.x + p.y; }
        case 1, 13: { return -p.x + p.y; }
        case 2: { return p.x - p.y; }
        case 3: { return -p.x - p.y; }
        case 4: { return p.x + p.z; }
        case 5: { return -p.x + p.z; }
        case 6: { return p.x - p.z; }
        case 7: { return -p.x - p.z; }
        case 8: { return p.y + p.z; }
        case 9, 14: { return -p.y + p.z; }
        case 10: { return p.y - p.z; }
        default: { return -p.y - p.z; }
    }
}

fn perlin_corner(c: vec3<i32>, d: vec3<f32>, o: vec3<i32>) -> f32 {
    return perlin_gradient(perlin_hash(c + o), d - vec3<f32>(o));
}

fn quintic(x: vec3<f32>) -> vec3<f32> {
    let t = clamp(x, vec3<f32>(0.0), vec3<f32>(1.0));
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

// The crate's `linear`: b * alpha + a * (1 - alpha).
fn noise_lerp(a: f32, b: f32, alpha: f32) -> f32 {
    return b * alpha + a * (1.0 - alpha);
}

fn perlin_3d(p: vec3<f32>) -> f32 {
    let t = vec3<i32>(trunc(p));
    let corner = select(t, t - vec3<i32>(1), p <= vec3<f32>(0.0));
    let d = p - vec3<f32>(corner);
    let g000 = perlin_corner(corner, d, vec3<i32>(0, 0, 0));
    let g100 = perlin_corner(corner, d, vec3<i32>(1, 0, 0));
    let g010 = perlin_corner(corner, d, vec3<i32>(0, 1, 0));
    let g110 = perlin_corner(corner, d, vec3<i32>(1, 1, 0));
    let g001 = perlin_corner(corner, d, vec3<i32>(0, 0, 1));
    let g101 = perlin_corner(corner, d, vec3<i32>(1, 0, 1));
    let g011 = perlin_corner(corner, d, vec3<i32>(0, 1, 1));
    let g111 = perlin_corner(corner, d, vec3<i32>(1, 1, 1));
    let c = quintic(d);
    let r = noise_lerp(
        noise_lerp(noise_lerp(g000, g001, c.z), noise_lerp(g010, g011, c.z), c.y),
        noise_lerp(noise_lerp(g100, g101, c.z), noise_lerp(g110, g111, c.z), c.y),
        c.x,
    ) * PERLIN_SCALE;
    return clamp(r, -1.0, 1.0);
}

fn fbm(scene: SceneParams, p: vec3<f32>) -> f32 {
    var freq = scene.noise_frequency;
    var amp = 1.0;
    var sum = 0.0;
    for (var k = 0u; k < scene.noise_octaves; k++) {
        sum += amp * perlin_3d(p * freq);
        freq *= scene.noise_lacunarity;
        amp *= scene.noise_gain;
    }
    return sum;
}

// Hermite smoothstep, 0 below e0, 1 above e1 (e0 < e1 is validated on the CPU).
fn smoothstep_01(e0: f32, e1: f32, x: f32) -> f32 {
    let t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// d(p) = scale * max(0, fbm(p) + offset) * (1 - smoothstep(start, end, r(p))),
// with no noise evaluated where the falloff is zero.
fn noise_density(scene: SceneParams, is_box: bool, p: vec3<f32>) -> f32 {
    let r = normalized_radius(scene, is_box, p);
    let keep = 1.0 - smoothstep_01(scene.noise_falloff_start, scene.noise_falloff_end, r);
    if keep <= 0.0 {
        return 0.0;
    }
    let v = max(fbm(scene, p) + scene.noise_offset, 0.0);
    return scene.noise_scale * v * keep;
}
