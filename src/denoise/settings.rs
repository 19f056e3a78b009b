//! What the denoiser is asked to do: [`DenoiseSettings`] (iterations, strength),
//! the scene's `[denoise]` table ([`DenoiseDesc`]) and the refusal of values
//! outside their range ([`DenoiseError`], naming the key as a scene writes it).
//!
//! How it works: a scene may carry `[denoise]` with `enabled`, `iterations` and
//! `strength`; every key has a default, and the table itself is optional
//! ([`crate::scene::Scene::denoise`]). [`settings_for`] turns a scene's table into
//! checked settings (the scene build calls it, so a bad value is refused when the
//! scene loads); [`enabled_for`] says whether the image is shown denoised: by
//! default only for volpath, whose noise the filter is tuned for.

use crate::error::SceneError;
use crate::scene::{IntegratorKind, Scene};
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;

/// Allowed `denoise.iterations`: 0 (the mean unchanged) to 8 (the last pass
/// reaches 2^7 = 128 pixels, wider than any cloud feature worth keeping).
pub const ITERATIONS: RangeInclusive<u32> = 0..=8;

/// Allowed `denoise.strength`, in standard errors: below 0.1 every weight but
/// the centre's is ~0 (nothing is filtered); above 16 a difference of 16 standard
/// errors, far beyond noise, would still be averaged across.
pub const STRENGTH: RangeInclusive<f32> = 0.1..=16.0;

/// How strongly the image is denoised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenoiseSettings {
    /// A-trous passes; pass `i` spaces its taps `2^i` pixels apart.
    pub iterations: u32,
    /// Width of the range weight in standard errors: two pixels whose colours
    /// differ by `strength` combined standard errors weigh `e^-1` of two equal ones.
    pub strength: f32,
}

impl Default for DenoiseSettings {
    /// Tuned on `ms_cloud` at 128x128 and 256x256 (docs/denoise.md has the
    /// tables): strength 5 moves the mean over the cloud by -0.2 % (128) and
    /// -0.5 % (256) at 5 spp, for an RMSE 1.5 to 5 % above the best (strength
    /// 4, which moves it by -0.7 and -1.0 %); 5 passes (taps up to 16 px apart)
    /// because at 512x512 the cloud's features are 4x wider in pixels than at
    /// 128x128, where 3 passes did as well as 6 (within 5 %, 3 the best).
    fn default() -> Self {
        Self { iterations: 5, strength: 5.0 }
    }
}

impl DenoiseSettings {
    /// Refuses values outside [`ITERATIONS`] and [`STRENGTH`].
    pub fn validate(&self) -> Result<(), DenoiseError> {
        if !ITERATIONS.contains(&self.iterations) {
            return Err(DenoiseError::new("denoise.iterations", self.iterations, &ITERATIONS));
        }
        // `contains` is false for NaN too.
        if !STRENGTH.contains(&self.strength) {
            return Err(DenoiseError::new("denoise.strength", self.strength, &STRENGTH));
        }
        Ok(())
    }
}

/// A denoise setting outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {value}: must be in [{min}, {max}]")]
pub struct DenoiseError {
    /// The key as a scene writes it (`denoise.strength`).
    pub key: &'static str,
    /// The offending value, as given.
    pub value: String,
    /// Smallest allowed value.
    pub min: String,
    /// Largest allowed value.
    pub max: String,
}

impl DenoiseError {
    fn new<T: std::fmt::Display>(key: &'static str, value: impl std::fmt::Display, range: &RangeInclusive<T>) -> Self {
        Self { key, value: value.to_string(), min: range.start().to_string(), max: range.end().to_string() }
    }
}

impl From<DenoiseError> for SceneError {
    fn from(e: DenoiseError) -> Self {
        let reason = format!("must be in [{}, {}]", e.min, e.max);
        SceneError::Invalid { key: e.key.to_owned(), value: e.value, reason }
    }
}

/// `[denoise]` as a scene file writes it (every key optional).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DenoiseDesc {
    /// Show the image denoised; absent: yes for `render.integrator = "volpath"`,
    /// no otherwise (see [`enabled_for`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// [`DenoiseSettings::iterations`]. Signed so that a negative value is
    /// refused with the key named rather than by the parser.
    pub iterations: i64,
    /// [`DenoiseSettings::strength`].
    pub strength: f64,
}

impl Default for DenoiseDesc {
    fn default() -> Self {
        let d = DenoiseSettings::default();
        Self { enabled: None, iterations: d.iterations as i64, strength: d.strength as f64 }
    }
}

impl DenoiseDesc {
    /// The checked settings this table gives.
    pub fn settings(&self) -> Result<DenoiseSettings, DenoiseError> {
        let iterations = u32::try_from(self.iterations)
            .map_err(|_| DenoiseError::new("denoise.iterations", self.iterations, &ITERATIONS))?;
        // f64 -> f32 first: a value beyond f32 becomes infinite and is refused.
        let s = DenoiseSettings { iterations, strength: self.strength as f32 };
        s.validate()?;
        Ok(s)
    }
}

/// The checked settings of `scene`'s `[denoise]` (the defaults without one).
pub fn settings_for(scene: &Scene) -> Result<DenoiseSettings, DenoiseError> {
    scene.denoise.unwrap_or_default().settings()
}

/// Whether `scene` is shown denoised: `denoise.enabled` if given, else only
/// for volpath.
pub fn enabled_for(scene: &Scene) -> bool {
    scene.denoise.and_then(|d| d.enabled).unwrap_or(scene.render.integrator == IntegratorKind::Volpath)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load::parse_scene_with_overrides;

    #[test]
    fn bad_settings_are_refused_with_the_key_named() {
        assert_eq!(DenoiseSettings::default().validate(), Ok(()));
        for (s, key) in [
            (DenoiseSettings { iterations: 9, ..Default::default() }, "denoise.iterations"),
            (DenoiseSettings { strength: 0.0, ..Default::default() }, "denoise.strength"),
            (DenoiseSettings { strength: f32::NAN, ..Default::default() }, "denoise.strength"),
            (DenoiseSettings { strength: 17.0, ..Default::default() }, "denoise.strength"),
        ] {
            let e = s.validate().unwrap_err();
            assert_eq!(e.key, key, "{s:?}");
            let text = e.to_string();
            assert!(text.starts_with(key) && text.contains("must be in ["), "{text}");
        }
        // Through a scene: refused when the scene loads, the key and value named.
        for (o, key, value) in [
            ("denoise.iterations=-1", "denoise.iterations", "-1"),
            ("denoise.strength=1e300", "denoise.strength", "inf"),
            ("denoise.strength=0.01", "denoise.strength", "0.01"),
        ] {
            let scene = parse_scene_with_overrides("", "t", &[o.into()]).unwrap();
            let e = SceneError::from(settings_for(&scene).unwrap_err()).to_string();
            assert!(e.contains(key) && e.contains(value), "{o}: {e}");
        }
        let e = crate::load_preset("ms_cloud", &["denoise.iterations=20".into()]).unwrap_err().to_string();
        assert!(e.contains("denoise.iterations = 20") && e.contains("[0, 8]"), "{e}");
        let e = parse_scene_with_overrides("", "t", &["denoise.radius=3".into()]).unwrap_err().to_string();
        assert!(e.contains("radius"), "{e}");
    }

    #[test]
    fn the_table_is_reachable_by_set_and_on_by_default_for_volpath() {
        let s = parse_scene_with_overrides("", "t", &["denoise.strength=3".into()]).unwrap();
        assert_eq!(settings_for(&s), Ok(DenoiseSettings { strength: 3.0, ..Default::default() }));
        assert!(!enabled_for(&s), "the ray marcher is not denoised by default");
        let v = parse_scene_with_overrides("", "t", &["render.integrator=volpath".into()]).unwrap();
        assert!(v.denoise.is_none() && enabled_for(&v));
        assert_eq!(settings_for(&v), Ok(DenoiseSettings::default()));
        let off = parse_scene_with_overrides(
            "[denoise]\nenabled = false\niterations = 3\n",
            "t",
            &["render.integrator=volpath".into()],
        )
        .unwrap();
        assert!(!enabled_for(&off));
        assert_eq!(settings_for(&off).unwrap().iterations, 3);
        // Saved and read back the same; a scene without the table writes none.
        assert_eq!(parse_scene_with_overrides(&off.to_toml().unwrap(), "t", &[]).unwrap(), off);
        assert!(!v.to_toml().unwrap().contains("denoise"));
        // What is shown, not what is rendered: changing it restarts nothing.
        assert_eq!(off.render_part(), Scene { denoise: None, ..off.clone() }.render_part());
        assert!(off.render_part().denoise.is_none());
    }
}
