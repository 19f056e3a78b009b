// Cell-centred trilinear grid lookup, as src/density/grid.rs and the scene
// conventions: voxel centres at integer g = (p - min) * voxels_per_unit - 0.5,
// clamped to the edge voxels out to the box faces, zero outside the box; data x
// fastest, then y, then z.
//
// The entry-point file (render_entry.wgsl) defines
// `grid_fetch(which: u32, index: u32) -> f32`, `which` being a constant that
// picks the buffer.

fn grid_lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

fn grid_lookup(grid: GridParams, which: u32, p: vec3<f32>) -> f32 {
    if any(p < grid.min) || any(p > grid.max) {
        return 0.0;
    }
    let res = vec3<u32>(grid.res_x, grid.res_y, grid.res_z);
    let last = res - vec3<u32>(1u);
    let gc = clamp((p - grid.min) * grid.voxels_per_unit - 0.5, vec3<f32>(0.0), vec3<f32>(last));
    let base = min(vec3<u32>(floor(gc)), last);
    let f = gc - vec3<f32>(base);
    let next = min(base + vec3<u32>(1u), last);
    let rx = res.x;
    let rxy = res.x * res.y;
    let z0 = base.z * rxy;
    let z1 = next.z * rxy;
    let y0 = base.y * rx;
    let y1 = next.y * rx;
    let c00 = grid_lerp(grid_fetch(which, z0 + y0 + base.x), grid_fetch(which, z0 + y0 + next.x), f.x);
    let c10 = grid_lerp(grid_fetch(which, z0 + y1 + base.x), grid_fetch(which, z0 + y1 + next.x), f.x);
    let c01 = grid_lerp(grid_fetch(which, z1 + y0 + base.x), grid_fetch(which, z1 + y0 + next.x), f.x);
    let c11 = grid_lerp(grid_fetch(which, z1 + y1 + base.x), grid_fetch(which, z1 + y1 + next.x), f.x);
    return grid_lerp(grid_lerp(c00, c10, f.y), grid_lerp(c01, c11, f.y), f.z);
}
