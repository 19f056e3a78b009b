//! The voxel grid's trilinear lookup for eight points at once, with AVX2: the
//! vector form of [`Grid::lookup`], which it matches bit for bit.
//!
//! How it works: the same steps as the scalar lookup, each on eight lanes. The
//! box test becomes a lane mask (ordered comparisons, so a NaN lane is
//! outside); the clamp is `max` then `min`, whose x86 forms return their second
//! operand when the comparison fails, exactly as glam's `Vec3::clamp` does; the
//! truncating conversion is the floor for the clamped, non-negative
//! coordinates. Instead of the scalar path's offset tables, each axis offset is
//! computed, `(i / 4) * brick_stride + (i % 4) * voxel_stride` (the same
//! numbers: the tables are built by that formula), so a lookup is eight
//! gathers of voxels and the arithmetic; the lerps run in the scalar order
//! (`a + (b - a) t`, no fused multiply-add), so each lane's value is the scalar
//! one's. Lanes outside the box compute a clamped, in-range lookup and are
//! then zeroed by the mask.

use super::Grid;
use super::chunk::{CHUNK, PointChunk};
use std::arch::x86_64::*;

/// Whether the grid's brick storage is small enough for the gathers' signed
/// 32-bit indices.
#[inline]
pub(super) fn fits_gather(grid: &Grid) -> bool {
    grid.bricks.len() <= i32::MAX as usize
}

/// The densities of the first `len` points of `points` (and of the rest of
/// their group of eight).
///
/// # Safety
/// The CPU must support AVX2 ([`super::chunk::avx2`]), and
/// [`fits_gather`] must hold for `grid`.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn lookup_chunk(grid: &Grid, points: &PointChunk, len: usize, out: &mut [f32; CHUNK]) {
    // The eight-lane groups that hold one of the first `len` points.
    for half in 0..len.div_ceil(8).min(CHUNK / 8) {
        let lanes = half * 8..half * 8 + 8;
        // SAFETY: each range is 8 in-bounds floats; unaligned loads and stores.
        unsafe {
            let x = _mm256_loadu_ps(points.x[lanes.clone()].as_ptr());
            let y = _mm256_loadu_ps(points.y[lanes.clone()].as_ptr());
            let z = _mm256_loadu_ps(points.z[lanes.clone()].as_ptr());
            _mm256_storeu_ps(out[lanes].as_mut_ptr(), lookup8(grid, x, y, z));
        }
    }
}

/// One axis: the lane mask "inside [lo, hi]", the clamped voxel coordinate's
/// fraction, and the offsets of the voxel below and of its upper neighbour.
#[target_feature(enable = "avx2")]
fn axis(grid: &Grid, a: usize, p: __m256) -> (__m256, __m256, __m256i, __m256i) {
    let (lo, hi) = (grid.min[a], grid.max[a]);
    let inside = _mm256_and_ps(
        _mm256_cmp_ps::<_CMP_GE_OQ>(p, _mm256_set1_ps(lo)),
        _mm256_cmp_ps::<_CMP_LE_OQ>(p, _mm256_set1_ps(hi)),
    );
    let g = _mm256_sub_ps(
        _mm256_mul_ps(_mm256_sub_ps(p, _mm256_set1_ps(lo)), _mm256_set1_ps(grid.voxels_per_unit[a])),
        _mm256_set1_ps(0.5),
    );
    let g = _mm256_min_ps(_mm256_max_ps(g, _mm256_setzero_ps()), _mm256_set1_ps(grid.hi[a]));
    let base = _mm256_cvttps_epi32(g);
    let f = _mm256_sub_ps(g, _mm256_cvtepi32_ps(base));
    // res - 1 < 2^31 (fits_gather), so the signed minimum is the unsigned one.
    let upper =
        _mm256_min_epi32(_mm256_add_epi32(base, _mm256_set1_epi32(1)), _mm256_set1_epi32(grid.res[a] as i32 - 1));
    let axes = grid.axes[a];
    let offset = |i: __m256i| {
        _mm256_add_epi32(
            _mm256_mullo_epi32(_mm256_srli_epi32::<2>(i), _mm256_set1_epi32(axes.brick_stride as i32)),
            _mm256_mullo_epi32(_mm256_and_si256(i, _mm256_set1_epi32(3)), _mm256_set1_epi32(axes.voxel_stride as i32)),
        )
    };
    (inside, f, offset(base), offset(upper))
}

/// [`Grid::lookup`] of eight points.
#[target_feature(enable = "avx2")]
fn lookup8(grid: &Grid, x: __m256, y: __m256, z: __m256) -> __m256 {
    let (in_x, fx, x0, x1) = axis(grid, 0, x);
    let (in_y, fy, y0, y1) = axis(grid, 1, y);
    let (in_z, fz, z0, z1) = axis(grid, 2, z);
    let inside = _mm256_and_ps(_mm256_and_ps(in_x, in_y), in_z);
    let data = grid.bricks.as_ptr();
    // SAFETY: every lane's three axis offsets are those of a voxel inside the
    // grid (coordinates clamped to [0, res - 1]); their sum is that voxel's
    // index in the brick storage, below its length (< 2^31, fits_gather).
    let v = |a: __m256i, b: __m256i, c: __m256i| unsafe {
        _mm256_i32gather_ps::<4>(data, _mm256_add_epi32(_mm256_add_epi32(a, b), c))
    };
    let lerp = |a: __m256, b: __m256, t: __m256| _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t));
    let c00 = lerp(v(x0, y0, z0), v(x1, y0, z0), fx);
    let c10 = lerp(v(x0, y1, z0), v(x1, y1, z0), fx);
    let c01 = lerp(v(x0, y0, z1), v(x1, y0, z1), fx);
    let c11 = lerp(v(x0, y1, z1), v(x1, y1, z1), fx);
    _mm256_and_ps(lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz), inside)
}
