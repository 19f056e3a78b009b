//! `[animation]`: the frames of a sequence or a simulation, how fast they play,
//! and which one a render shows.
//!
//! How it works: plain serde values as written; absent `first` and `last` are
//! found from the files of an OpenVDB sequence when the scene is built
//! ([`crate::sequence`]); [`AnimationDesc::check`] refuses values no frame range
//! can have, naming the key.

use crate::error::SceneError;
use crate::sequence::pattern::MAX_FRAME;
use serde::{Deserialize, Serialize};

/// The most frames per second a sequence plays at (a display refreshes at most a
/// few hundred times a second; more would only drop frames).
pub const MAX_FPS: f64 = 1000.0;

/// The largest frame cache, MB (the viewer's load-ahead memory).
pub const MAX_CACHE_MB: u64 = 1 << 20;

/// `[animation]` of a scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnimationDesc {
    /// First frame; absent: the lowest frame number found on disk.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first: Option<i64>,
    /// Last frame; absent: the highest frame number found on disk.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last: Option<i64>,
    /// Frames per second of playback (and of a simulation's time step); default 24.
    pub fps: f64,
    /// Playback starts again at `first` after `last` (true, the default) or holds `last`.
    #[serde(rename = "loop")]
    pub looping: bool,
    /// The frame a render shows (`volscope render`, the viewer's playhead); absent: `first`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<i64>,
    /// Memory the viewer may hold loaded frames in, MB; default 2048.
    pub cache_mb: u64,
}

impl Default for AnimationDesc {
    fn default() -> Self {
        Self { first: None, last: None, fps: 24.0, looping: true, frame: None, cache_mb: 2048 }
    }
}

impl AnimationDesc {
    /// True when the scene says nothing of animation.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Refuses values no sequence can have, naming the key.
    pub fn check(&self) -> Result<(), SceneError> {
        for (key, v) in
            [("animation.first", self.first), ("animation.last", self.last), ("animation.frame", self.frame)]
        {
            if let Some(f) = v
                && f.abs() > MAX_FRAME
            {
                return Err(SceneError::invalid(key, f, format!("frame numbers are within +-{MAX_FRAME}")));
            }
        }
        if let (Some(a), Some(b)) = (self.first, self.last)
            && a > b
        {
            return Err(SceneError::invalid("animation.last", b, format!("is before animation.first = {a}")));
        }
        if !self.fps.is_finite() || self.fps <= 0.0 || self.fps > MAX_FPS {
            return Err(SceneError::invalid("animation.fps", self.fps, format!("must be in (0, {MAX_FPS}]")));
        }
        if self.cache_mb == 0 || self.cache_mb > MAX_CACHE_MB {
            return Err(SceneError::invalid(
                "animation.cache_mb",
                self.cache_mb,
                format!("must be in [1, {MAX_CACHE_MB}] MB"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_keys_parse() {
        let a: AnimationDesc = toml::from_str("first = 3\nlast = 9\nfps = 12\nloop = false\nframe = 4").unwrap();
        assert_eq!((a.first, a.last, a.fps, a.looping, a.frame), (Some(3), Some(9), 12.0, false, Some(4)));
        assert!(a.check().is_ok());
        assert!(AnimationDesc::default().is_default());
        assert!(toml::from_str::<AnimationDesc>("frames = 3").is_err(), "unknown keys are refused");
    }

    #[test]
    fn refuses_what_no_range_can_be_naming_the_key() {
        let bad = |a: AnimationDesc, key: &str| {
            let e = a.check().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        };
        let d = AnimationDesc::default;
        bad(AnimationDesc { first: Some(5), last: Some(2), ..d() }, "animation.last");
        bad(AnimationDesc { fps: f64::NAN, ..d() }, "animation.fps");
        bad(AnimationDesc { fps: 0.0, ..d() }, "animation.fps");
        bad(AnimationDesc { fps: -24.0, ..d() }, "animation.fps");
        bad(AnimationDesc { frame: Some(MAX_FRAME + 1), ..d() }, "animation.frame");
        bad(AnimationDesc { cache_mb: 0, ..d() }, "animation.cache_mb");
    }
}
