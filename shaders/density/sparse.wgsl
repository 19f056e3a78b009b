// Sparse brick grid lookup, as src/density/sparse/mod.rs (read its `//!` doc):
// index coordinates g = M * p + index_offset (M's rows index_row_x, _y, _z: the
// world-to-index matrix, any turn of the grid) with a voxel's value at its
// integer coordinate; a top table of chunk numbers (128^3 voxels each), chunks
// of 4096 brick numbers (x fastest), bricks of 512 values (x fastest); chunk 0 and
// brick 0 are the background. SparseParams: see gpu_types.rs.
//
// The entry-point file (render_entry.wgsl) defines
// `sparse_value(index: u32) -> f32` and `sparse_index(index: u32) -> u32`, two
// views of the density buffer.

// Continuous index coordinates beyond this are outside any top table (as
// INDEX_LIMIT in sparse/mod.rs): the background, and no i32 overflow in floor + 1.
const SPARSE_INDEX_LIMIT: f32 = 1073741824.0;

fn sparse_brick(sp: SparseParams, ijk: vec3<i32>) -> u32 {
    // >> on i32 is arithmetic in WGSL: the floor of ijk / 128, as on the CPU.
    let c = (ijk >> vec3<u32>(7u)) - sp.chunk_origin;
    if any(c < vec3<i32>(0)) || any(vec3<u32>(c) >= sp.chunk_dims) {
        return 0u;
    }
    let cu = vec3<u32>(c);
    let t = cu.x + sp.chunk_dims.x * (cu.y + sp.chunk_dims.y * cu.z);
    let chunk = sparse_index(sp.top_offset + t);
    let b = vec3<u32>((ijk >> vec3<u32>(3u)) & vec3<i32>(15));
    return sparse_index(sp.chunk_offset + chunk * 4096u + (b.x | (b.y << 4u) | (b.z << 8u)));
}

fn sparse_voxel(sp: SparseParams, ijk: vec3<i32>) -> f32 {
    let brick = sparse_brick(sp, ijk);
    let l = vec3<u32>(ijk & vec3<i32>(7));
    return sparse_value(sp.brick_offset + brick * 512u + (l.x | (l.y << 3u) | (l.z << 6u)));
}

fn sparse_lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

fn sparse_lookup(sp: SparseParams, p: vec3<f32>) -> f32 {
    let g = vec3<f32>(dot(sp.index_row_x, p), dot(sp.index_row_y, p), dot(sp.index_row_z, p)) + sp.index_offset;
    // Every axis compared, so that a NaN on any of them fails the test too.
    if !all(abs(g) < vec3<f32>(SPARSE_INDEX_LIMIT)) {
        return sp.background;
    }
    let base = floor(g);
    let f = g - base;
    let i = vec3<i32>(base);
    let c000 = sparse_voxel(sp, i);
    let c100 = sparse_voxel(sp, i + vec3<i32>(1, 0, 0));
    let c010 = sparse_voxel(sp, i + vec3<i32>(0, 1, 0));
    let c110 = sparse_voxel(sp, i + vec3<i32>(1, 1, 0));
    let c001 = sparse_voxel(sp, i + vec3<i32>(0, 0, 1));
    let c101 = sparse_voxel(sp, i + vec3<i32>(1, 0, 1));
    let c011 = sparse_voxel(sp, i + vec3<i32>(0, 1, 1));
    let c111 = sparse_voxel(sp, i + vec3<i32>(1, 1, 1));
    let y0 = sparse_lerp(sparse_lerp(c000, c100, f.x), sparse_lerp(c010, c110, f.x), f.y);
    let y1 = sparse_lerp(sparse_lerp(c001, c101, f.x), sparse_lerp(c011, c111, f.x), f.y);
    return sparse_lerp(y0, y1, f.z);
}
