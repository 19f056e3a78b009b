//! Procedural density: fBm of improved Perlin noise (the `noise` crate's
//! [`noise::Perlin`], values in [-1, 1]) with a smooth falloff toward the
//! volume's boundary, as in `scene-conventions.md`:
//! `d(p) = scale * max(0, fbm(p) + offset) * (1 - smoothstep(start, end, r(p)))`.
//!
//! How it works: the falloff is evaluated first, and where it is zero (outside
//! `falloff_end`) no noise is evaluated. Octaves are summed in f64, as the noise
//! crate computes, and the result is returned as f32.

use super::DensityField;
use crate::scene::NoiseDesc;
use crate::shape::Shape;
use glam::Vec3;
use noise::permutationtable::{NoiseHasher, PermutationTable};
use noise::{NoiseFn, Perlin};

/// The procedural density of a scene.
#[derive(Clone, Debug)]
pub struct NoiseDensity {
    perlin: Perlin,
    desc: NoiseDesc,
    shape: Shape,
}

impl NoiseDensity {
    /// A validated noise description placed in `shape` (whose centre and radius
    /// drive the falloff).
    pub fn new(desc: NoiseDesc, shape: Shape) -> Self {
        Self { perlin: Perlin::new(desc.seed), desc, shape }
    }

    /// The parameters.
    pub fn desc(&self) -> &NoiseDesc {
        &self.desc
    }

    /// The 256 entries of the permutation table the Perlin noise hashes with: what
    /// the GPU backend uploads to compute the same noise.
    pub fn permutation(&self) -> [u32; 256] {
        let table = PermutationTable::new(self.desc.seed);
        std::array::from_fn(|i| table.hash(&[i as isize]) as u32)
    }

    /// The shape whose centre and radius drive the falloff.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// fBm at `p`, before remapping.
    pub fn fbm(&self, p: Vec3) -> f64 {
        let mut freq = self.desc.frequency;
        let mut amp = 1.0;
        let mut sum = 0.0;
        let p = p.as_dvec3();
        for _ in 0..self.desc.octaves {
            let q = p * freq;
            sum += amp * self.perlin.get([q.x, q.y, q.z]);
            freq *= self.desc.lacunarity;
            amp *= self.desc.gain;
        }
        sum
    }
}

/// Hermite smoothstep, 0 below `e0`, 1 above `e1` (e0 < e1).
#[inline]
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl DensityField for NoiseDensity {
    #[inline]
    fn density(&self, p: Vec3) -> f32 {
        let r = self.shape.normalized_radius(p) as f64;
        let keep = 1.0 - smoothstep(self.desc.falloff_start, self.desc.falloff_end, r);
        if keep <= 0.0 {
            return 0.0;
        }
        let v = (self.fbm(p) + self.desc.offset).max(0.0);
        (self.desc.scale * v * keep) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_sphere() -> Shape {
        Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }
    }

    #[test]
    fn matches_the_conventions_formula() {
        let n = NoiseDensity::new(NoiseDesc::default(), unit_sphere());
        let perlin = Perlin::new(0);
        for p in [Vec3::new(0.1, 0.2, 0.3), Vec3::new(-0.5, 0.4, 0.1), Vec3::new(0.0, 0.85, 0.0)] {
            let q = p.as_dvec3();
            let fbm: f64 = (0..5)
                .map(|k| {
                    let s = 2.5 * 2f64.powi(k);
                    perlin.get([q.x * s, q.y * s, q.z * s]) * 2f64.powf(-0.4 * k as f64)
                })
                .sum();
            let expected = 5.0 * fbm.max(0.0) * (1.0 - smoothstep(0.8, 1.0, q.length()));
            assert!((n.density(p) as f64 - expected).abs() < 1e-5, "{p}: {} vs {expected}", n.density(p));
        }
    }

    #[test]
    fn zero_beyond_the_falloff_and_never_negative() {
        let n = NoiseDensity::new(NoiseDesc::default(), unit_sphere());
        assert_eq!(n.density(Vec3::new(0.0, 1.0, 0.0)), 0.0);
        assert_eq!(n.density(Vec3::new(0.7, 0.7, 0.2)), 0.0);
        let mut positive = 0;
        for i in 0..2000 {
            let t = i as f32 * 0.001;
            let d = n.density(Vec3::new(t - 1.0, 0.3 * t - 0.3, 0.1));
            assert!(d >= 0.0 && d.is_finite());
            positive += (d > 0.0) as u32;
        }
        assert!(positive > 100, "the cloud should not be empty: {positive}");
    }
}
