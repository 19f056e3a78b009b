//! `Rgb`: a scene value that is either one number (grey) or an `[r, g, b]` triple.
//!
//! How it works: a hand-written serde visitor accepts an integer, a float or a
//! sequence of exactly three numbers, so a malformed value fails with an error that
//! says what was expected (and, through `toml`, where). Grey values are written
//! back as a single number so saved scenes stay as short as the ones people write.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// A scalar-or-RGB scene value, kept in f64 as read; see [`Rgb::to_vec3`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub [f64; 3]);

impl Rgb {
    /// The same value in all three channels.
    pub const fn grey(v: f64) -> Self {
        Self([v, v, v])
    }

    /// True when all three channels hold the same value.
    pub fn is_grey(&self) -> bool {
        self.0[0] == self.0[1] && self.0[1] == self.0[2]
    }

    /// The value as the f32 vector the renderers use.
    pub fn to_vec3(&self) -> glam::Vec3 {
        glam::Vec3::new(self.0[0] as f32, self.0[1] as f32, self.0[2] as f32)
    }

    /// The largest channel.
    pub fn max_channel(&self) -> f64 {
        self.0[0].max(self.0[1]).max(self.0[2])
    }
}

impl Serialize for Rgb {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.is_grey() { s.serialize_f64(self.0[0]) } else { self.0.serialize(s) }
    }
}

struct RgbVisitor;

impl<'de> Visitor<'de> for RgbVisitor {
    type Value = Rgb;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or an [r, g, b] array of three numbers")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Rgb, E> {
        Ok(Rgb::grey(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Rgb, E> {
        Ok(Rgb::grey(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Rgb, E> {
        Ok(Rgb::grey(v as f64))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Rgb, A::Error> {
        let mut out = [0.0; 3];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq.next_element::<f64>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(4, &self));
        }
        Ok(Rgb(out))
    }
}

impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(RgbVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize, Serialize)]
    struct W {
        v: Rgb,
    }

    #[test]
    fn reads_scalars_and_triples() {
        let w: W = toml::from_str("v = 2").unwrap();
        assert_eq!(w.v, Rgb::grey(2.0));
        let w: W = toml::from_str("v = 0.5").unwrap();
        assert_eq!(w.v, Rgb::grey(0.5));
        let w: W = toml::from_str("v = [1, 2.5, 3]").unwrap();
        assert_eq!(w.v, Rgb([1.0, 2.5, 3.0]));
    }

    #[test]
    fn rejects_wrong_lengths_and_types() {
        for bad in ["v = [1, 2]", "v = [1, 2, 3, 4]", "v = \"red\"", "v = [1, \"x\", 3]"] {
            let err = toml::from_str::<W>(bad).err().expect(bad).to_string();
            assert!(err.contains("line 1"), "{bad}: {err}");
        }
    }

    #[test]
    fn grey_round_trips_as_a_number() {
        let s = toml::to_string(&W { v: Rgb::grey(3.0) }).unwrap();
        assert_eq!(s.trim(), "v = 3.0");
        let s = toml::to_string(&W { v: Rgb([1.0, 2.0, 3.0]) }).unwrap();
        let back: W = toml::from_str(&s).unwrap();
        assert_eq!(back.v, Rgb([1.0, 2.0, 3.0]));
    }
}
