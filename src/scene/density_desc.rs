//! `medium.density` in a scene file: a number (constant density) or a table whose
//! `kind` is `"noise"` (procedural fBm of Perlin noise), `"grid"` (a `.vol` file)
//! `"vdb"` (a grid of an OpenVDB file) or `"smoke"` (the smoke solver's density,
//! [`super::SmokeDesc`]).
//!
//! How it works: like [`super::Rgb`], a hand-written visitor tells a number from a
//! table; the table goes to an internally tagged enum whose variants reject unknown
//! keys, so `{ kind = "noise", octave = 3 }` fails naming `octave`.

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

use super::SmokeDesc;

/// What `medium.density` says.
#[derive(Clone, Debug, PartialEq)]
pub enum DensityDesc {
    /// The same density everywhere inside the volume (a homogeneous medium).
    Constant(f64),
    /// Procedural fBm of improved Perlin noise, see [`NoiseDesc`].
    Noise(NoiseDesc),
    /// A voxel grid read from a Mitsuba `.vol` file, see [`GridDesc`].
    Grid(GridDesc),
    /// A float grid of an OpenVDB file, see [`VdbDesc`].
    Vdb(VdbDesc),
    /// The density of the smoke solver filling the box volume, see [`SmokeDesc`].
    Smoke(SmokeDesc),
}

impl Default for DensityDesc {
    fn default() -> Self {
        Self::Constant(1.0)
    }
}

/// Parameters of the procedural density
/// `d(p) = scale * max(0, fbm(p) + offset) * (1 - smoothstep(falloff_start, falloff_end, r(p)))`
/// with `fbm(p) = sum_{k < octaves} gain^k * noise(frequency * lacunarity^k * p)` and
/// `r(p)` the distance from the volume's centre normalised by its radius (a box uses
/// the largest per-axis distance over the half extent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseDesc {
    /// Multiplies the remapped noise (density units).
    pub scale: f64,
    /// Spatial frequency of the first octave, cycles per scene unit.
    pub frequency: f64,
    /// Number of octaves summed (1 to 16).
    pub octaves: u32,
    /// Frequency ratio between successive octaves.
    pub lacunarity: f64,
    /// Amplitude ratio between successive octaves.
    pub gain: f64,
    /// Added to the fBm before clamping at zero (negative values thin the medium out).
    pub offset: f64,
    /// Normalised radius where the edge falloff starts.
    pub falloff_start: f64,
    /// Normalised radius where the density reaches zero.
    pub falloff_end: f64,
    /// Seed of the Perlin permutation table.
    pub seed: u32,
}

impl Default for NoiseDesc {
    /// The Scratchapixel noise of `scene-conventions.md`.
    fn default() -> Self {
        Self {
            scale: 5.0,
            frequency: 2.5,
            octaves: 5,
            lacunarity: 2.0,
            // 2^-0.4, the conventions' per-octave amplitude ratio.
            gain: 0.757_858_283_255_199,
            offset: 0.0,
            falloff_start: 0.8,
            falloff_end: 1.0,
            seed: 0,
        }
    }
}

/// A density grid file placed in the scene's box volume.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridDesc {
    /// Path of the `.vol` file, relative to the scene file.
    pub path: String,
    /// Multiplies every voxel value.
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

/// A float grid of an OpenVDB file, placed in the world by the file's own
/// transform, then turned by `up`, then by `transform` (rotate, scale,
/// translate), then fitted into the canonical volume with `fit`:
/// `world' = translate + scale * (R_rotate * (R_up * world_file))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VdbDesc {
    /// Path of the `.vdb` file, relative to the scene file.
    pub path: String,
    /// The grid's name; absent: "density", else the file's first float grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<String>,
    /// Multiplies every voxel value.
    #[serde(default = "one")]
    pub scale: f64,
    /// Which axis of the file points up: `z` turns a Z-up file (Blender) so
    /// that its +z is the world's +y; applied first, before `transform`.
    #[serde(default, skip_serializing_if = "UpAxis::is_y")]
    pub up: UpAxis,
    /// Moves the grid further: `world' = translate + scale * (R_rotate * world)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transform: Option<TransformDesc>,
    /// Scales and centres the active voxels' box into [-1, 1]^3 (the canonical
    /// volume's box), after `transform`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fit: bool,
}

/// The up axis of a vdb file (`medium.density.up`). The world is Y-up (the
/// scene conventions); Blender writes Z-up, Houdini and EmberGen Y-up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// The file's +y is up: no turn.
    #[default]
    Y,
    /// The file's +z is up: turned by -90 degrees about x, `(x, y, z) -> (x, z, -y)`.
    Z,
}

impl UpAxis {
    /// Whether this is the default (Y up), for serialization.
    pub fn is_y(&self) -> bool {
        *self == Self::Y
    }
}

/// `transform = { rotate = ..., scale = ..., translate = ... }` of a vdb
/// density: `world' = translate + scale * (R_rotate * world)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformDesc {
    /// Degrees about x, y and z, applied in that order (Blender's "XYZ Euler":
    /// the matrix `Rz * Ry * Rx`) about the world origin, before the scale;
    /// default [0, 0, 0].
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub rotate: [f64; 3],
    /// A number or [x, y, z]; default 1.
    #[serde(default = "unit_scale")]
    pub scale: super::Rgb,
    /// World offset added after the scale; default 0.
    #[serde(default)]
    pub translate: [f64; 3],
}

impl Default for TransformDesc {
    /// No turn, scale 1, no offset.
    fn default() -> Self {
        Self { rotate: [0.0; 3], scale: unit_scale(), translate: [0.0; 3] }
    }
}

fn unit_scale() -> super::Rgb {
    super::Rgb::grey(1.0)
}

fn is_zero3(v: &[f64; 3]) -> bool {
    *v == [0.0; 3]
}

#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum DensityTable {
    Noise(NoiseDesc),
    Grid(GridDesc),
    Vdb(VdbDesc),
    Smoke(SmokeDesc),
}

impl Serialize for DensityDesc {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Constant(v) => s.serialize_f64(*v),
            Self::Noise(n) => DensityTable::Noise(n.clone()).serialize(s),
            Self::Grid(g) => DensityTable::Grid(g.clone()).serialize(s),
            Self::Vdb(v) => DensityTable::Vdb(v.clone()).serialize(s),
            Self::Smoke(m) => DensityTable::Smoke(m.clone()).serialize(s),
        }
    }
}

struct DensityVisitor;

impl<'de> Visitor<'de> for DensityVisitor {
    type Value = DensityDesc;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or a table with kind = \"noise\", \"grid\", \"vdb\" or \"smoke\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<DensityDesc, E> {
        Ok(DensityDesc::Constant(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<DensityDesc, E> {
        Ok(DensityDesc::Constant(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<DensityDesc, E> {
        Ok(DensityDesc::Constant(v as f64))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<DensityDesc, A::Error> {
        let table = DensityTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
        Ok(match table {
            DensityTable::Noise(n) => DensityDesc::Noise(n),
            DensityTable::Grid(g) => DensityDesc::Grid(g),
            DensityTable::Vdb(v) => DensityDesc::Vdb(v),
            DensityTable::Smoke(m) => DensityDesc::Smoke(m),
        })
    }
}

impl<'de> Deserialize<'de> for DensityDesc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(DensityVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Serialize)]
    struct W {
        density: DensityDesc,
    }

    #[test]
    fn reads_every_form() {
        let w: W = toml::from_str("density = 1.25").unwrap();
        assert_eq!(w.density, DensityDesc::Constant(1.25));
        let w: W = toml::from_str("density = { kind = \"noise\", octaves = 3 }").unwrap();
        let DensityDesc::Noise(n) = w.density else { panic!() };
        assert_eq!(n.octaves, 3);
        assert_eq!(n.frequency, 2.5);
        let w: W = toml::from_str("density = { kind = \"grid\", path = \"a.vol\" }").unwrap();
        assert_eq!(w.density, DensityDesc::Grid(GridDesc { path: "a.vol".into(), scale: 1.0 }));
    }

    #[test]
    fn rejects_unknown_keys_and_kinds() {
        let e = toml::from_str::<W>("density = { kind = \"noise\", octave = 3 }").err().unwrap();
        assert!(e.to_string().contains("octave"), "{e}");
        let e = toml::from_str::<W>("density = { kind = \"fluid\" }").err().unwrap();
        assert!(e.to_string().contains("fluid"), "{e}");
        let e = toml::from_str::<W>("density = { kind = \"grid\" }").err().unwrap();
        assert!(e.to_string().contains("path"), "{e}");
        // An unknown up axis, named with the key's line and the choices.
        let e = toml::from_str::<W>("density = { kind = \"vdb\", path = \"a.vdb\", up = \"x\" }").err().unwrap();
        assert!(e.to_string().contains("up = \"x\"") && e.to_string().contains("`y` or `z`"), "{e}");
    }

    #[test]
    fn round_trips() {
        for d in [
            DensityDesc::Constant(2.0),
            DensityDesc::Noise(NoiseDesc::default()),
            DensityDesc::Grid(GridDesc { path: "x.vol".into(), scale: 2.0 }),
            DensityDesc::Vdb(VdbDesc {
                path: "x.vdb".into(),
                grid: Some("smoke".into()),
                scale: 0.5,
                up: UpAxis::Z,
                transform: Some(TransformDesc {
                    rotate: [10.0, -20.0, 30.0],
                    scale: crate::scene::Rgb([1.0, 2.0, 3.0]),
                    translate: [0.0, 1.0, 0.0],
                }),
                fit: true,
            }),
            DensityDesc::Vdb(VdbDesc {
                path: "y.vdb".into(),
                grid: None,
                scale: 1.0,
                up: UpAxis::Y,
                transform: Some(TransformDesc::default()),
                fit: false,
            }),
            DensityDesc::Smoke(SmokeDesc::default()),
        ] {
            let s = toml::to_string(&W { density: d.clone() }).unwrap();
            let back: W = toml::from_str(&s).unwrap();
            assert_eq!(back.density, d, "{s}");
        }
    }
}
