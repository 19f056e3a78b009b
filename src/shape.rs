//! Volume boundaries: a sphere or an axis-aligned box. Outside is vacuum.
//!
//! How it works: [`Shape::intersect`] returns the entry and exit parameters
//! (t0, t1) of a ray with t0 clamped to 0, so a ray starting inside the volume
//! (the camera inside, or a light ray from a sample point) marches from its origin.
//! The sphere uses the `b^2 - c` form with the origin shifted to the centre; the box
//! uses slabs, with a zero direction component decided explicitly (inside the slab
//! or not), exactly as `shaders/shape.wgsl` does.

use crate::camera::Ray;
use glam::Vec3;

/// The volume's boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Sphere of `radius` around `center`.
    Sphere {
        /// Centre (world).
        center: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
    /// Axis-aligned box.
    Box {
        /// Minimum corner (world).
        min: Vec3,
        /// Maximum corner (world), componentwise > min.
        max: Vec3,
    },
}

impl Shape {
    /// (t0, t1) with 0 <= t0 <= t1 where the ray is inside, or `None`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, f32)> {
        let (t0, t1) = match *self {
            Shape::Sphere { center, radius } => {
                let oc = ray.origin - center;
                let b = oc.dot(ray.dir);
                let c = oc.length_squared() - radius * radius;
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let s = disc.sqrt();
                (-b - s, -b + s)
            }
            Shape::Box { min, max } => {
                // Slabs, one axis at a time. A zero direction component is decided
                // explicitly: the ray lies in that slab for every t when its origin
                // is within [min, max] (faces included: the box is closed), and
                // never otherwise. Left to IEEE arithmetic, 0 * inf = NaN would make
                // a ray on a min face miss and one on a max face hit.
                let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
                for axis in 0..3 {
                    let (o, d, lo, hi) = (ray.origin[axis], ray.dir[axis], min[axis], max[axis]);
                    if d == 0.0 {
                        if o < lo || o > hi {
                            return None;
                        }
                    } else {
                        let inv = 1.0 / d;
                        let (a, b) = ((lo - o) * inv, (hi - o) * inv);
                        t0 = t0.max(a.min(b));
                        t1 = t1.min(a.max(b));
                    }
                }
                (t0, t1)
            }
        };
        let t0 = t0.max(0.0);
        (t1 > t0).then_some((t0, t1))
    }

    /// The axis-aligned bounds of the shape.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Shape::Sphere { center, radius } => (center - Vec3::splat(radius), center + Vec3::splat(radius)),
            Shape::Box { min, max } => (min, max),
        }
    }

    /// Centre of the shape.
    pub fn center(&self) -> Vec3 {
        let (lo, hi) = self.bounds();
        (lo + hi) * 0.5
    }

    /// Distance from `p` (inside or on the shape) to where a ray toward `dir` leaves
    /// it; 0 when `p` is outside and the ray misses. Used for closed-form light
    /// transmittance.
    #[inline]
    pub fn exit_distance(&self, p: Vec3, dir: Vec3) -> f32 {
        match self.intersect(&Ray { origin: p, dir }) {
            Some((t0, t1)) => t1 - t0,
            None => 0.0,
        }
    }

    /// Distance from the centre normalised so the surface is at 1 (the box uses the
    /// largest per-axis distance over its half extent). Drives the noise falloff.
    #[inline]
    pub fn normalized_radius(&self, p: Vec3) -> f32 {
        match *self {
            Shape::Sphere { center, radius } => (p - center).length() / radius,
            Shape::Box { min, max } => {
                let half = (max - min) * 0.5;
                ((p - (min + max) * 0.5).abs() / half).max_element()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray { origin: Vec3::from(o), dir: Vec3::from(d).normalize() }
    }

    #[test]
    fn sphere_chords() {
        let s = Shape::Sphere { center: Vec3::ZERO, radius: 1.0 };
        assert_eq!(s.intersect(&ray([0.0, 0.0, 4.0], [0.0, 0.0, -1.0])), Some((3.0, 5.0)));
        // Camera inside: marching starts at the eye.
        assert_eq!(s.intersect(&ray([0.0, 0.0, 0.5], [0.0, 0.0, -1.0])), Some((0.0, 1.5)));
        assert_eq!(s.intersect(&ray([0.0, 2.0, 4.0], [0.0, 0.0, -1.0])), None);
        // Behind the ray.
        assert_eq!(s.intersect(&ray([0.0, 0.0, 4.0], [0.0, 0.0, 1.0])), None);
        // Grazing: a chord of length ~0, never NaN.
        if let Some((a, b)) = s.intersect(&ray([0.0, 1.0, 4.0], [0.0, 0.0, -1.0])) {
            assert!(a.is_finite() && b.is_finite() && b - a < 1e-2);
        }
    }

    #[test]
    fn box_chords_including_axis_parallel_rays() {
        let b = Shape::Box { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) };
        assert_eq!(b.intersect(&ray([0.0, 0.0, 4.0], [0.0, 0.0, -1.0])), Some((3.0, 5.0)));
        // Origin on a slab plane with a zero direction component: 0 * inf must not poison.
        assert_eq!(b.intersect(&ray([1.0, 0.0, 4.0], [0.0, 0.0, -1.0])).map(|(a, c)| c - a), Some(2.0));
        assert_eq!(b.intersect(&ray([0.0, 0.0, 0.0], [1.0, 0.0, 0.0])), Some((0.0, 1.0)));
        assert_eq!(b.intersect(&ray([2.0, 0.0, 4.0], [0.0, 0.0, -1.0])), None);
        let (_, t1) = b.intersect(&ray([0.0, 0.0, 4.0], [1.0, 1.0, -4.0])).unwrap();
        assert!(t1.is_finite());
    }

    #[test]
    fn rays_lying_in_a_face_hit_on_min_and_max_faces_alike() {
        let b = Shape::Box { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) };
        for axis in 0..3 {
            for face in [-1.0f32, 1.0] {
                // Origin on the face plane of `axis`, travelling along another axis
                // (zero component on `axis`), from outside toward the box.
                let other = (axis + 1) % 3;
                let mut o = [0.0f32; 3];
                o[axis] = face;
                o[other] = 4.0;
                let mut d = [0.0f32; 3];
                d[other] = -1.0;
                assert_eq!(b.intersect(&ray(o, d)), Some((3.0, 5.0)), "axis {axis}, face {face}");
                // Negative zero in the direction is the same ray.
                d[axis] = -0.0;
                assert_eq!(b.intersect(&ray(o, d)), Some((3.0, 5.0)), "axis {axis}, face {face}, -0");
                // Just outside the face: a miss.
                o[axis] = face * 1.000_001;
                d[axis] = 0.0;
                assert_eq!(b.intersect(&ray(o, d)), None, "axis {axis}, outside {face}");
            }
        }
    }

    #[test]
    fn exit_distance_and_radius() {
        let s = Shape::Sphere { center: Vec3::ZERO, radius: 2.0 };
        assert!((s.exit_distance(Vec3::ZERO, Vec3::X) - 2.0).abs() < 1e-6);
        assert!((s.normalized_radius(Vec3::new(0.0, 1.0, 0.0)) - 0.5).abs() < 1e-6);
        let b = Shape::Box { min: Vec3::ZERO, max: Vec3::new(2.0, 4.0, 2.0) };
        assert!((b.normalized_radius(Vec3::new(1.0, 4.0, 1.0)) - 1.0).abs() < 1e-6);
        assert!((b.exit_distance(Vec3::new(1.0, 1.0, 1.0), Vec3::Y) - 3.0).abs() < 1e-6);
    }
}
