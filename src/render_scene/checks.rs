//! The checks of single values, each naming the key and the value it refuses:
//! finite numbers, ranges, RGB triples, points, step counts and integers. The
//! validation of whole parts of a scene (`validate`) and the vdb loader build on
//! them.

use crate::error::SceneError;
use crate::limits::{self, MAX_COORD, MAX_VALUE};
use glam::Vec3;
use std::ops::RangeInclusive;

/// `v` if it is finite.
pub(super) fn finite(key: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() { Ok(v) } else { Err(SceneError::invalid(key, v, "must be a finite number")) }
}

/// `v` as f32 if it is finite and inside `range`.
pub(super) fn in_range(key: &str, v: f64, range: &RangeInclusive<f64>) -> Result<f32, SceneError> {
    finite(key, v)?;
    let (lo, hi) = (*range.start(), *range.end());
    if !range.contains(&v) {
        return Err(SceneError::invalid(key, v, format!("must lie in [{lo}, {hi}]")));
    }
    Ok(v as f32)
}

/// `v` as f32 if it is in [0, MAX_VALUE].
pub(super) fn non_negative(key: &str, v: f64) -> Result<f32, SceneError> {
    in_range(key, v, &(0.0..=MAX_VALUE))
}

/// An RGB value with every channel in [0, MAX_VALUE].
pub(super) fn rgb(key: &str, v: &crate::scene::Rgb) -> Result<Vec3, SceneError> {
    for c in v.0 {
        if !c.is_finite() || !(0.0..=MAX_VALUE).contains(&c) {
            return Err(SceneError::invalid(key, v.0, format!("every channel must be finite and in [0, {MAX_VALUE}]")));
        }
    }
    Ok(v.to_vec3())
}

/// A finite point inside the coordinate range.
pub(super) fn point(key: &str, v: [f64; 3]) -> Result<Vec3, SceneError> {
    for c in v {
        if !c.is_finite() || c.abs() > MAX_COORD {
            return Err(SceneError::invalid(key, v, format!("coordinates must be finite with |x| <= {MAX_COORD}")));
        }
    }
    Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
}

/// A subsegment count in [`limits::STEPS`].
pub(super) fn steps(key: &str, v: u32) -> Result<u32, SceneError> {
    if !limits::STEPS.contains(&v) {
        let (lo, hi) = (limits::STEPS.start(), limits::STEPS.end());
        return Err(SceneError::invalid(key, v, format!("must be an integer in [{lo}, {hi}]")));
    }
    Ok(v)
}

/// An integer inside `range`, as u32 (the range lies in u32's).
pub(super) fn int_in_range(key: &str, v: i64, range: &RangeInclusive<i64>) -> Result<u32, SceneError> {
    if !range.contains(&v) {
        let (lo, hi) = (range.start(), range.end());
        return Err(SceneError::invalid(key, v, format!("must be an integer in [{lo}, {hi}]")));
    }
    Ok(v as u32)
}
