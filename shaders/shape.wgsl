// Volume boundaries, as src/shape.rs: entry and exit parameters (t0, t1) of a ray
// with t0 clamped to 0; the ray hits when t1 > t0. A box treats a zero direction
// component explicitly (inside the slab, faces included: no constraint; outside:
// a miss), exactly as src/shape.rs does, so that a ray lying in a face hits on min
// and max faces alike and no NaN of 0 * inf is ever compared.

fn intersect_sphere(o: vec3<f32>, d: vec3<f32>, center: vec3<f32>, radius: f32) -> vec2<f32> {
    let oc = o - center;
    let b = dot(oc, d);
    let c = dot(oc, oc) - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return vec2<f32>(0.0, -1.0);
    }
    let s = sqrt(disc);
    return vec2<f32>(max(-b - s, 0.0), -b + s);
}

fn intersect_box(o: vec3<f32>, d: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec2<f32> {
    var t0 = -3.4e38;
    var t1 = 3.4e38;
    for (var i = 0; i < 3; i++) {
        if d[i] == 0.0 {
            if o[i] < lo[i] || o[i] > hi[i] {
                return vec2<f32>(0.0, -1.0);
            }
        } else {
            let inv = 1.0 / d[i];
            let a = (lo[i] - o[i]) * inv;
            let b = (hi[i] - o[i]) * inv;
            t0 = max(t0, min(a, b));
            t1 = min(t1, max(a, b));
        }
    }
    return vec2<f32>(max(t0, 0.0), t1);
}

fn intersect_shape(scene: SceneParams, is_box: bool, o: vec3<f32>, d: vec3<f32>) -> vec2<f32> {
    if is_box {
        return intersect_box(o, d, scene.shape_a, scene.shape_b);
    }
    return intersect_sphere(o, d, scene.shape_a, scene.shape_radius);
}

// Distance from the centre with the surface at 1 (a box uses the largest
// per-axis distance over its half extent): drives the noise falloff.
fn normalized_radius(scene: SceneParams, is_box: bool, p: vec3<f32>) -> f32 {
    if is_box {
        let half = (scene.shape_b - scene.shape_a) * 0.5;
        let q = abs(p - (scene.shape_a + scene.shape_b) * 0.5) / half;
        return max(q.x, max(q.y, q.z));
    }
    return length(p - scene.shape_a) / scene.shape_radius;
}
