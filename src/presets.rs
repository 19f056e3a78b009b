//! Scenes embedded in the binary, so `--preset NAME` and the viewer work from any
//! folder. The files live in `assets/scenes/`; grids they name are embedded too
//! (see [`crate::assets`]).

use crate::error::SceneError;

/// Name of the default preset.
pub const DEFAULT_PRESET: &str = "homogeneous_sphere";

/// (name, TOML text) of every preset, in display order.
pub const PRESETS: &[(&str, &str)] = &[
    ("homogeneous_sphere", include_str!("../assets/scenes/homogeneous_sphere.toml")),
    ("scratchapixel_homogeneous", include_str!("../assets/scenes/scratchapixel_homogeneous.toml")),
    ("scratchapixel_noise", include_str!("../assets/scenes/scratchapixel_noise.toml")),
    ("dense_cloud", include_str!("../assets/scenes/dense_cloud.toml")),
    ("backlit_anisotropic", include_str!("../assets/scenes/backlit_anisotropic.toml")),
    ("emissive", include_str!("../assets/scenes/emissive.toml")),
    ("baked_cloud", include_str!("../assets/scenes/baked_cloud.toml")),
    ("ms_cloud", include_str!("../assets/scenes/ms_cloud.toml")),
    ("backlit_cloud", include_str!("../assets/scenes/backlit_cloud.toml")),
    ("white_furnace", include_str!("../assets/scenes/white_furnace.toml")),
    ("vdb_plume", include_str!("../assets/scenes/vdb_plume.toml")),
    ("smoke_plume", include_str!("../assets/scenes/smoke_plume.toml")),
    ("smoke_sequence", include_str!("../assets/scenes/smoke_sequence.toml")),
];

/// The TOML text of a preset.
pub fn preset_text(name: &str) -> Result<&'static str, SceneError> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| SceneError::UnknownPreset {
        name: name.to_owned(),
        known: PRESETS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
    })
}

/// The longest summary [`summary`] gives, in characters (before its "...").
const SUMMARY_CHARS: usize = 110;

/// The first sentence of preset `name`'s leading comment (what the scene is),
/// or `None` for an unknown preset or one without a comment.
pub fn summary(name: &str) -> Option<String> {
    let text = preset_text(name).ok()?;
    let comment: Vec<&str> =
        text.lines().map_while(|l| l.strip_prefix('#')).map(str::trim).take_while(|l| !l.is_empty()).collect();
    let joined = comment.join(" ");
    let first = joined.split_inclusive(". ").next().unwrap_or(&joined).trim_end();
    // A comment without a full stop soon (one that goes on to a command line)
    // is cut at a word near SUMMARY_CHARS.
    let first = if first.chars().count() > SUMMARY_CHARS {
        let cut: String = first.chars().take(SUMMARY_CHARS).collect();
        format!("{}...", cut.rsplit_once(' ').map_or(cut.as_str(), |(head, _)| head))
    } else {
        first.to_string()
    };
    (!first.is_empty()).then_some(first)
}

#[cfg(test)]
mod summary_tests {
    use super::*;

    #[test]
    fn every_preset_has_a_short_summary() {
        for (name, _) in PRESETS {
            let s = summary(name).unwrap_or_else(|| panic!("{name}: no summary"));
            assert!(s.chars().count() <= SUMMARY_CHARS + 3, "{name}: {s}");
            assert!(!s.contains("volscope bake"), "{name}: a command line in the summary: {s}");
        }
        assert_eq!(summary("no such preset"), None);
    }
}
