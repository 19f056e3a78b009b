//! `medium.emission` in a scene file: an RGB radiance Le (a number or
//! `[r, g, b]`, the conventions' form), or a table driven by a grid of the
//! density's OpenVDB file: `{ kind = "blackbody", grid = "temperature", ... }`
//! or `{ kind = "grid_scale", grid = "flames", color = [...] }`.
//!
//! How it works: as for [`super::DensityDesc`], a visitor tells a number or an
//! array (an [`Rgb`]) from a table, which goes to an internally tagged enum
//! whose variants reject unknown keys. [`BlackbodyDesc`]'s constructors give
//! the mappings a grid file opened alone takes ([`crate::grid_scene`]):
//! Blender's Principled Volume defaults (its Temperature 1000 K, Quick Smoke's
//! blackbody intensity 1), Blender's flame, and kelvin.

use super::Rgb;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// What `medium.emission` says.
#[derive(Clone, Debug, PartialEq)]
pub enum EmissionDesc {
    /// The same emitted radiance Le everywhere (scaled by sigma_a(x) as always).
    Constant(Rgb),
    /// Le from a temperature grid through the blackbody spectrum, see [`BlackbodyDesc`].
    Blackbody(BlackbodyDesc),
    /// Le = color times a grid's value, see [`GridScaleDesc`].
    GridScale(GridScaleDesc),
}

/// Blackbody emission: temperature `T = (value - offset) * scale` kelvin from
/// the grid, emitted radiance `intensity * blackbody(T)` (see
/// [`crate::blackbody`] for the colour and its normalisation), none below 100 K.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlackbodyDesc {
    /// The temperature grid's name in the density's file; default "temperature".
    #[serde(default = "temperature")]
    pub grid: String,
    /// Another OpenVDB file to read the grid from (relative to the scene file);
    /// default: the density's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Kelvin per grid unit.
    #[serde(default = "one")]
    pub scale: f64,
    /// Subtracted from the value before `scale`.
    #[serde(default)]
    pub offset: f64,
    /// Multiplies the radiance (1: Blender's "blackbody intensity" 1).
    #[serde(default = "one")]
    pub intensity: f64,
}

/// Emission scaled by a grid: Le(x) = color * value(x).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridScaleDesc {
    /// The grid's name in the density's file.
    pub grid: String,
    /// Another OpenVDB file to read the grid from; default: the density's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Emitted radiance where the grid's value is 1.
    pub color: Rgb,
}

impl BlackbodyDesc {
    /// Blender's Principled Volume's default Temperature: kelvin per unit of its
    /// temperature attribute (Blender 3.4.1's node defaults, read in Blender).
    pub const BLENDER_TEMPERATURE_K: f64 = 1000.0;
    /// The Blackbody Intensity Blender's Quick Smoke ("Fire + Smoke") sets; the
    /// node's own default is 0, no glow (Blender 3.4's `object_quick_effects.py`).
    pub const BLENDER_QUICK_SMOKE_INTENSITY: f64 = 1.0;
    /// Blender's default fluid domain "Maximum" flame temperature, in units of
    /// [`Self::BLENDER_TEMPERATURE_K`]: where the flame is 1 its Principled Volume sees
    /// temperature 3, 3000 K (Blender 3.4.1's `flame_max_temp`, read in Blender).
    pub const BLENDER_FLAME_MAX_TEMP: f64 = 3.0;

    /// A temperature grid as Blender's Principled Volume reads a temperature
    /// attribute: `T = value * 1000 K`, intensity as Quick Smoke sets it.
    pub fn blender_attribute(grid: &str) -> Self {
        Self {
            grid: grid.into(),
            path: None,
            scale: Self::BLENDER_TEMPERATURE_K,
            offset: 0.0,
            intensity: Self::BLENDER_QUICK_SMOKE_INTENSITY,
        }
    }

    /// A flame mask (0 to about 1) as Blender shows a smoke domain's flame:
    /// `T = flame * 3000 K`, intensity as Quick Smoke sets it. Blender's own
    /// map is `(1.5 + 1.5 * flame) * 1000 K` where flame > 0.01 and 0 K below
    /// (ignition 1.5, maximum 3.0): an affine map with a cut, which
    /// `(value - offset) * scale` can only hold by glowing at 1500 K in all the
    /// smoke without flame. This one agrees at flame 0 (no glow) and 1
    /// (3000 K) and is cooler between (1500 K at 0.5, Blender 2250 K).
    pub fn blender_flame(grid: &str) -> Self {
        Self { scale: Self::BLENDER_TEMPERATURE_K * Self::BLENDER_FLAME_MAX_TEMP, ..Self::blender_attribute(grid) }
    }

    /// A temperature grid in kelvin: `T = value`, intensity 1.
    pub fn kelvin(grid: &str) -> Self {
        Self { scale: 1.0, intensity: 1.0, ..Self::blender_attribute(grid) }
    }
}

fn temperature() -> String {
    "temperature".into()
}

fn one() -> f64 {
    1.0
}

#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum EmissionTable {
    Blackbody(BlackbodyDesc),
    GridScale(GridScaleDesc),
}

impl EmissionDesc {
    /// The grid the emission reads, if any, and the file named for it.
    pub fn grid(&self) -> Option<(&str, Option<&str>)> {
        match self {
            Self::Constant(_) => None,
            Self::Blackbody(b) => Some((&b.grid, b.path.as_deref())),
            Self::GridScale(g) => Some((&g.grid, g.path.as_deref())),
        }
    }
}

impl Serialize for EmissionDesc {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Constant(c) => c.serialize(s),
            Self::Blackbody(b) => EmissionTable::Blackbody(b.clone()).serialize(s),
            Self::GridScale(g) => EmissionTable::GridScale(g.clone()).serialize(s),
        }
    }
}

struct EmissionVisitor;

impl<'de> Visitor<'de> for EmissionVisitor {
    type Value = EmissionDesc;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number, an [r, g, b] array, or a table with kind = \"blackbody\" or \"grid_scale\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<EmissionDesc, E> {
        Ok(EmissionDesc::Constant(Rgb::grey(v)))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<EmissionDesc, E> {
        Ok(EmissionDesc::Constant(Rgb::grey(v as f64)))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<EmissionDesc, E> {
        Ok(EmissionDesc::Constant(Rgb::grey(v as f64)))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<EmissionDesc, A::Error> {
        Ok(EmissionDesc::Constant(Rgb::deserialize(de::value::SeqAccessDeserializer::new(seq))?))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<EmissionDesc, A::Error> {
        Ok(match EmissionTable::deserialize(de::value::MapAccessDeserializer::new(map))? {
            EmissionTable::Blackbody(b) => EmissionDesc::Blackbody(b),
            EmissionTable::GridScale(g) => EmissionDesc::GridScale(g),
        })
    }
}

impl<'de> Deserialize<'de> for EmissionDesc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(EmissionVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Serialize, Debug, PartialEq)]
    struct W {
        e: EmissionDesc,
    }

    #[test]
    fn reads_every_form_and_round_trips() {
        let w: W = toml::from_str("e = [1, 0.5, 0]").unwrap();
        assert_eq!(w.e, EmissionDesc::Constant(Rgb([1.0, 0.5, 0.0])));
        let w: W = toml::from_str("e = 2").unwrap();
        assert_eq!(w.e, EmissionDesc::Constant(Rgb::grey(2.0)));
        let w: W = toml::from_str("e = { kind = \"blackbody\", scale = 1000 }").unwrap();
        let EmissionDesc::Blackbody(b) = &w.e else { panic!("{w:?}") };
        assert_eq!((b.grid.as_str(), b.scale, b.offset, b.intensity), ("temperature", 1000.0, 0.0, 1.0));
        let w2: W = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
        assert_eq!(w2, w);
        let w: W = toml::from_str("e = { kind = \"grid_scale\", grid = \"flames\", color = [1, 0.4, 0.1] }").unwrap();
        assert!(matches!(&w.e, EmissionDesc::GridScale(g) if g.grid == "flames"));
        let w2: W = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
        assert_eq!(w2, w);
    }

    #[test]
    fn rejects_unknown_kinds_and_keys() {
        let e = toml::from_str::<W>("e = { kind = \"neon\" }").unwrap_err().to_string();
        assert!(e.contains("neon"), "{e}");
        let e = toml::from_str::<W>("e = { kind = \"blackbody\", temp = 3 }").unwrap_err().to_string();
        assert!(e.contains("temp"), "{e}");
        let e = toml::from_str::<W>("e = { kind = \"grid_scale\", grid = \"f\" }").unwrap_err().to_string();
        assert!(e.contains("color"), "{e}");
    }
}
