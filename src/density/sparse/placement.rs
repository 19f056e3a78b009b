//! An affine placement `p' = linear * p + offset` in double precision: a sparse
//! grid's index-to-world map, and what a scene's `transform`, `up` and `fit` do
//! after the file's own map (the density and its emission grid share one).
//!
//! How it works: placements compose by [`Placement::then`] (matrix product, no
//! fused multiply-add), so a chain of scales and translations gives exactly the
//! per-axis products and sums it gave as scale-translate pairs: the zero
//! off-diagonal terms add exact zeros. Rotations are built from degrees by
//! [`rotation_xyz_deg`] with quarter turns exact, so a 90-degree turn is a signed
//! permutation (no 6e-17 leaking off the axes) and a turn and its inverse give
//! the identity bit for bit. [`Placement::box_of`] maps a box by its eight
//! corners (the image of a box under an affine map is the hull of its corners),
//! which is what keeps every bounds conservative under rotation.

use crate::vdb::IndexToWorld;
use glam::{DMat3, DVec3};

/// `p' = linear * p + offset`: points move by both, vectors by `linear` only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The 3x3 part (rotation, scale, mirror; columns are the images of the axes).
    pub linear: DMat3,
    /// Where the origin goes.
    pub offset: DVec3,
}

impl Default for Placement {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl From<IndexToWorld> for Placement {
    fn from(t: IndexToWorld) -> Self {
        Self::scale_translate(t.scale, t.translation)
    }
}

impl Placement {
    /// Leaves everything where it is.
    pub const IDENTITY: Self = Self { linear: DMat3::IDENTITY, offset: DVec3::ZERO };

    /// `p' = p * scale + translate`, per axis.
    pub fn scale_translate(scale: DVec3, translate: DVec3) -> Self {
        Self { linear: DMat3::from_diagonal(scale), offset: translate }
    }

    /// A turn about the origin.
    pub fn rotation(linear: DMat3) -> Self {
        Self { linear, offset: DVec3::ZERO }
    }

    /// Where the point `p` goes.
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.linear * p + self.offset
    }

    /// Where the vector `v` goes (a velocity, a displacement: no offset).
    pub fn vector(&self, v: DVec3) -> DVec3 {
        self.linear * v
    }

    /// `self` followed by `next`: `next.point(self.point(p))`.
    pub fn then(&self, next: &Placement) -> Self {
        Self { linear: next.linear * self.linear, offset: next.linear * self.offset + next.offset }
    }

    /// Whether the 3x3 part has no off-diagonal term (a scale, no turn or shear).
    pub fn is_diagonal(&self) -> bool {
        self.axis_permutation().is_some_and(|axes| axes.iter().enumerate().all(|(c, (r, _))| c == *r))
    }

    /// Where each index axis goes when the 3x3 part has one non-zero entry
    /// per row and column (a scale, maybe after quarter turns): for column c,
    /// the world axis it maps onto and the entry. `None` for any other map
    /// (a turn by other angles, a shear, a singular map).
    pub fn axis_permutation(&self) -> Option<[(usize, f64); 3]> {
        let m = self.linear.to_cols_array_2d();
        // The non-zero entry's row in each column, if it is the only one.
        let rows = m.map(|col| match col.iter().filter(|v| **v != 0.0).count() {
            1 => col.iter().position(|v| *v != 0.0),
            _ => None,
        });
        let [Some(r0), Some(r1), Some(r2)] = rows else { return None };
        (r0 != r1 && r1 != r2 && r0 != r2).then(|| [(r0, m[0][r0]), (r1, m[1][r1]), (r2, m[2][r2])])
    }

    /// The smallest axis-aligned box holding the image of the box [`lo`, `hi`]:
    /// the bounds of its eight corners' images.
    pub fn box_of(&self, lo: DVec3, hi: DVec3) -> (DVec3, DVec3) {
        let mut out = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for n in 0..8 {
            let pick = |bit: i32, a: f64, b: f64| if n & bit == 0 { a } else { b };
            let c = DVec3::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z));
            let w = self.point(c);
            out = (out.0.min(w), out.1.max(w));
        }
        out
    }

    /// The map back (`None` when the 3x3 part is singular or not finite). A
    /// map whose 3x3 part has one non-zero entry per row and column (a scale,
    /// maybe after quarter turns) inverts entry by entry, `1 / scale` and
    /// `-translate / scale`, as scale-translate maps always did, so a
    /// quarter-turned grid's inverse is the unturned one's, permuted.
    pub fn inverse(&self) -> Option<Self> {
        if let Some(axes) = self.axis_permutation() {
            // y_r = m_cr * x_c + t_r, so x_c = y_r * (1 / m_cr) - t_r / m_cr.
            let (mut inv, mut offset) = ([[0.0f64; 3]; 3], DVec3::ZERO);
            for (c, (r, m_cr)) in axes.into_iter().enumerate() {
                inv[r][c] = 1.0 / m_cr;
                offset[c] = -self.offset[r] / m_cr;
            }
            let inv = Self { linear: DMat3::from_cols_array_2d(&inv), offset };
            return (inv.linear.is_finite() && offset.is_finite()).then_some(inv);
        }
        let inv = self.linear.try_inverse()?;
        Some(Self { linear: inv, offset: -(inv * self.offset) })
    }
}

/// Sine and cosine of `deg` degrees, exact at multiples of 90 (where `sin` of a
/// rounded pi/2 gives 6e-17 instead of 0: a quarter turn must stay a signed
/// permutation, so that turning a grid by 90 degrees and back is the identity
/// bit for bit).
fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    match r {
        0.0 => (0.0, 1.0),
        90.0 => (1.0, 0.0),
        180.0 => (0.0, -1.0),
        270.0 => (-1.0, 0.0),
        _ => r.to_radians().sin_cos(),
    }
}

/// The turn of Blender's "XYZ Euler" order: about x by `deg[0]` first, then
/// about y, then about z (the matrix `Rz * Ry * Rx`), right-handed, degrees.
pub fn rotation_xyz_deg(deg: [f64; 3]) -> DMat3 {
    let (sx, cx) = sin_cos_deg(deg[0]);
    let (sy, cy) = sin_cos_deg(deg[1]);
    let (sz, cz) = sin_cos_deg(deg[2]);
    let rx = DMat3::from_cols(DVec3::X, DVec3::new(0.0, cx, sx), DVec3::new(0.0, -sx, cx));
    let ry = DMat3::from_cols(DVec3::new(cy, 0.0, -sy), DVec3::Y, DVec3::new(sy, 0.0, cy));
    let rz = DMat3::from_cols(DVec3::new(cz, sz, 0.0), DVec3::new(-sz, cz, 0.0), DVec3::Z);
    rz * ry * rx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_are_exact_and_xyz_order_holds() {
        // -90 about x: (x, y, z) -> (x, z, -y), the Z-up to Y-up turn, exactly.
        let r = rotation_xyz_deg([-90.0, 0.0, 0.0]);
        assert_eq!(r * DVec3::new(1.0, 2.0, 3.0), DVec3::new(1.0, 3.0, -2.0));
        assert_eq!(rotation_xyz_deg([90.0, 0.0, 0.0]) * r, DMat3::IDENTITY);
        assert_eq!(rotation_xyz_deg([0.0; 3]), DMat3::IDENTITY);
        // x first, then z: +y about x by 90 is +z, about z by 90 it stays +z;
        // the other order (z first) would take +y to -x and keep it there.
        let r = rotation_xyz_deg([90.0, 0.0, 90.0]);
        assert_eq!(r * DVec3::Y, DVec3::Z);
        assert_eq!(r * DVec3::X, DVec3::Y);
        // A general angle is a rotation (orthonormal, determinant 1).
        let r = rotation_xyz_deg([30.0, -47.0, 112.5]);
        assert!((r * r.transpose() - DMat3::IDENTITY).abs().to_cols_array().iter().all(|e| *e < 1e-15));
        assert!((r.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn diagonal_chains_keep_the_per_axis_arithmetic() {
        let (s0, t0) = (DVec3::new(0.1, 0.3, 0.7), DVec3::new(-1.3, 2.9, 0.11));
        let (s1, t1) = (DVec3::new(1.7, 3.1, 0.9), DVec3::new(0.37, -0.21, 5.3));
        let p = Placement::scale_translate(s0, t0).then(&Placement::scale_translate(s1, t1));
        assert!(p.is_diagonal());
        assert_eq!(p, Placement::scale_translate(s0 * s1, t0 * s1 + t1));
        let inv = p.inverse().unwrap();
        assert_eq!(inv, Placement::scale_translate(1.0 / (s0 * s1), -(t0 * s1 + t1) / (s0 * s1)));
        // A quarter turn inverts entry by entry too: three non-zero entries,
        // each the reciprocal of the forward map's.
        let turned = p.then(&Placement::rotation(rotation_xyz_deg([-90.0, 90.0, 0.0])));
        let back = turned.inverse().unwrap();
        let (f, b) = (turned.linear.to_cols_array_2d(), back.linear.to_cols_array_2d());
        let pairs: Vec<_> = (0..9).filter(|n| f[n / 3][n % 3] != 0.0).map(|n| (n / 3, n % 3)).collect();
        assert_eq!(pairs.len(), 3);
        assert!(pairs.iter().all(|&(c, r)| b[r][c] == 1.0 / f[c][r]));
        let q = DVec3::new(0.3, 0.5, 0.7);
        assert!(back.point(turned.point(q)).abs_diff_eq(q, 1e-15));
    }

    #[test]
    fn a_turned_box_holds_every_turned_point() {
        let p = Placement { linear: rotation_xyz_deg([30.0, 10.0, -20.0]) * 2.0, offset: DVec3::new(1.0, -2.0, 0.5) };
        let (lo, hi) = (DVec3::new(-1.0, 0.0, 2.0), DVec3::new(3.0, 1.0, 4.0));
        let (blo, bhi) = p.box_of(lo, hi);
        let mut s = 0.123f64;
        for _ in 0..1000 {
            let mut next = || {
                s = (s * 9301.0 + 0.49297).fract();
                s
            };
            let q = lo + (hi - lo) * DVec3::new(next(), next(), next());
            let w = p.point(q);
            assert!(w.cmpge(blo).all() && w.cmple(bhi).all(), "{w} outside {blo} .. {bhi}");
            let back = p.inverse().unwrap().point(w);
            assert!((back - q).abs().max_element() < 1e-12, "{back} vs {q}");
        }
        assert!(Placement::rotation(DMat3::ZERO).inverse().is_none());
    }
}
