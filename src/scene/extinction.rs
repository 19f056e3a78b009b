//! `medium.sigma_t` and `medium.albedo`: the other way to give the medium
//! (scene-conventions.md), and the rule for `--set` across the two ways.
//!
//! How it works: a scene gives either `sigma_a` and `sigma_s` or `sigma_t`
//! (extinction, scalar or RGB, >= 0) and `albedo` (sigma_s / sigma_t per
//! channel, in [0, 1]), never keys of both pairs. When read ([`resolve`], from
//! [`super::load`]), sigma_t and albedo become the pair the renderers use,
//! sigma_s = albedo sigma_t and sigma_a = sigma_t - sigma_s (in f64; >= 0
//! exactly, since albedo sigma_t rounds to at most sigma_t), and the two
//! fields are emptied, so a [`super::Scene`] in memory always holds sigma_a and
//! sigma_s and is saved that way. A key of the pair left out takes its value
//! from the default sigma_a and sigma_s (sigma_t 1.5, albedo 2/3).
//!
//! `--set` ([`rewrite_for_override`]): an override of one pair's key on a scene
//! written with the other pair first rewrites the scene's medium in the
//! override's pair, with the same coefficients, then sets the key. So
//! `--set medium.albedo=0.9` on a scene of sigma_a and sigma_s keeps its
//! extinction and changes the split, and `--set medium.sigma_a=0.1` on a scene
//! of sigma_t and albedo keeps its sigma_s. The rewrite goes through f64, so
//! the coefficients it keeps may move by an ulp of f64, far below the f32 the
//! renderers compute in.

use super::{MediumDesc, Rgb, Scene};
use crate::error::SceneError;
use crate::limits::MAX_VALUE;

/// Keys of the pair the renderers use.
const ABSORPTION_KEYS: [&str; 2] = ["sigma_a", "sigma_s"];
/// Keys of the other pair.
const EXTINCTION_KEYS: [&str; 2] = ["sigma_t", "albedo"];

/// (sigma_a, sigma_s) of extinction `sigma_t` at `albedo`, per channel.
pub fn split_extinction(sigma_t: Rgb, albedo: Rgb) -> (Rgb, Rgb) {
    let s: [f64; 3] = std::array::from_fn(|c| albedo.0[c] * sigma_t.0[c]);
    (Rgb(std::array::from_fn(|c| sigma_t.0[c] - s[c])), Rgb(s))
}

/// (sigma_t, albedo) of `sigma_a` and `sigma_s`, per channel; albedo 0 in a
/// channel with sigma_t = 0 (no medium: any albedo gives the same image).
pub fn extinction_of(sigma_a: Rgb, sigma_s: Rgb) -> (Rgb, Rgb) {
    let t: [f64; 3] = std::array::from_fn(|c| sigma_a.0[c] + sigma_s.0[c]);
    (Rgb(t), Rgb(std::array::from_fn(|c| if t[c] > 0.0 { sigma_s.0[c] / t[c] } else { 0.0 })))
}

impl MediumDesc {
    /// Gives the medium as extinction `sigma_t` and `albedo` (what a panel of
    /// extinction and albedo sets): sigma_a and sigma_s from
    /// [`split_extinction`], after the checks a scene file gets.
    pub fn set_extinction(&mut self, sigma_t: Rgb, albedo: Rgb) -> Result<(), SceneError> {
        check(sigma_t, albedo)?;
        (self.sigma_a, self.sigma_s) = split_extinction(sigma_t, albedo);
        (self.sigma_t, self.albedo) = (None, None);
        Ok(())
    }

    /// (sigma_t, albedo) of the medium: [`extinction_of`] its sigma_a and sigma_s.
    pub fn extinction(&self) -> (Rgb, Rgb) {
        extinction_of(self.sigma_a, self.sigma_s)
    }
}

/// sigma_t in [0, MAX_VALUE] and albedo in [0, 1], every channel finite.
fn check(sigma_t: Rgb, albedo: Rgb) -> Result<(), SceneError> {
    if sigma_t.0.iter().any(|c| !(0.0..=MAX_VALUE).contains(c)) {
        let reason = format!("every channel must be finite and in [0, {MAX_VALUE}]");
        return Err(SceneError::invalid("medium.sigma_t", sigma_t.0, reason));
    }
    if albedo.0.iter().any(|c| !(0.0..=1.0).contains(c)) {
        let reason = "every channel must be in [0, 1] (the albedo is sigma_s / sigma_t)";
        return Err(SceneError::invalid("medium.albedo", albedo.0, reason));
    }
    Ok(())
}

/// The `[medium]` keys of `written` among `keys`.
fn written_keys<'k>(written: &toml::Table, keys: &[&'k str]) -> Vec<&'k str> {
    let medium = written.get("medium").and_then(toml::Value::as_table);
    keys.iter().copied().filter(|k| medium.is_some_and(|m| m.contains_key(*k))).collect()
}

/// Turns a scene's `medium.sigma_t` / `medium.albedo` into sigma_a and
/// sigma_s; `written` is the TOML the scene came from, to refuse a scene that
/// also gives sigma_a or sigma_s (naming the keys).
pub(super) fn resolve(scene: &mut Scene, written: &toml::Table) -> Result<(), SceneError> {
    let m = &mut scene.medium;
    if m.sigma_t.is_none() && m.albedo.is_none() {
        return Ok(());
    }
    let both = written_keys(written, &ABSORPTION_KEYS);
    if !both.is_empty() {
        let given: Vec<String> =
            written_keys(written, &EXTINCTION_KEYS).into_iter().chain(both).map(|k| format!("medium.{k}")).collect();
        return Err(SceneError::Invalid {
            key: given.join(" and "),
            value: "given".into(),
            reason: "a medium is given either by sigma_a and sigma_s or by sigma_t and albedo, never keys of both \
                     pairs: keep one pair"
                .into(),
        });
    }
    let (default_t, default_albedo) = MediumDesc::default().extinction();
    let sigma_t = m.sigma_t.unwrap_or(default_t);
    let albedo = m.albedo.unwrap_or(default_albedo);
    m.set_extinction(sigma_t, albedo)
}

/// Before `--set medium.<key>`: where `key` belongs to one pair and `table`'s
/// medium is written with keys of the other, rewrites that medium in `key`'s
/// pair with the same coefficients (module doc). Values that are not numbers
/// or triples are left for the parse to refuse.
pub(super) fn rewrite_for_override(table: &mut toml::Table, key: &str) {
    let to_extinction = EXTINCTION_KEYS.contains(&key);
    if !to_extinction && !ABSORPTION_KEYS.contains(&key) {
        return;
    }
    let (from, to) =
        if to_extinction { (ABSORPTION_KEYS, EXTINCTION_KEYS) } else { (EXTINCTION_KEYS, ABSORPTION_KEYS) };
    let Some(medium) = table.get_mut("medium").and_then(toml::Value::as_table_mut) else {
        return;
    };
    if !from.iter().any(|k| medium.contains_key(*k)) {
        return;
    }
    let defaults = MediumDesc::default();
    let (default_t, default_albedo) = defaults.extinction();
    let default_of = |k: &str| match k {
        "sigma_a" => defaults.sigma_a,
        "sigma_s" => defaults.sigma_s,
        "sigma_t" => default_t,
        _ => default_albedo,
    };
    let mut values = [Rgb::grey(0.0); 2];
    for (v, k) in values.iter_mut().zip(from) {
        *v = match medium.get(k).cloned().map(toml::Value::try_into::<Rgb>) {
            None => default_of(k),
            Some(Ok(rgb)) => rgb,
            Some(Err(_)) => return,
        };
    }
    let converted =
        if to_extinction { extinction_of(values[0], values[1]) } else { split_extinction(values[0], values[1]) };
    for k in from {
        medium.remove(k);
    }
    for (k, v) in to.iter().zip([converted.0, converted.1]) {
        if let Ok(v) = toml::Value::try_from(v) {
            medium.insert((*k).to_owned(), v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load::{parse_scene, parse_scene_with_overrides};

    #[test]
    fn sigma_t_and_albedo_become_sigma_a_and_sigma_s() {
        let s = parse_scene("[medium]\nsigma_t = 2.0\nalbedo = [0.5, 0.25, 1]\n", "t").unwrap();
        assert_eq!(s.medium.sigma_s, Rgb([1.0, 0.5, 2.0]));
        assert_eq!(s.medium.sigma_a, Rgb([1.0, 1.5, 0.0]));
        assert_eq!((s.medium.sigma_t, s.medium.albedo), (None, None));
        // The missing key of the pair comes from the defaults (sigma_t 1.5, albedo 2/3).
        let s = parse_scene("[medium]\nalbedo = 1\n", "t").unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(0.0), Rgb::grey(1.5)));
        let s = parse_scene("[medium]\nsigma_t = 3\n", "t").unwrap();
        assert!((s.medium.sigma_s.0[0] - 2.0).abs() < 1e-15, "{:?}", s.medium.sigma_s);
        // Saved, the scene reads back the same (as sigma_a and sigma_s).
        assert_eq!(parse_scene(&s.to_toml().unwrap(), "saved").unwrap(), s);
    }

    #[test]
    fn keys_of_both_pairs_are_refused_naming_them() {
        for (text, keys) in [
            ("sigma_t = 1\nsigma_a = 0.5\n", ["medium.sigma_t", "medium.sigma_a"]),
            ("albedo = 0.5\nsigma_s = 0.5\n", ["medium.albedo", "medium.sigma_s"]),
        ] {
            let e = parse_scene(&format!("[medium]\n{text}"), "t").unwrap_err().to_string();
            assert!(keys.iter().all(|k| e.contains(k)) && e.contains("never"), "{e}");
        }
    }

    #[test]
    fn out_of_range_values_are_refused_naming_the_key() {
        for (text, key) in [
            ("albedo = 1.5", "medium.albedo"),
            ("albedo = [0.5, -0.1, 0.5]", "medium.albedo"),
            ("sigma_t = -1", "medium.sigma_t"),
            ("sigma_t = 1e13", "medium.sigma_t"),
        ] {
            let e = parse_scene(&format!("[medium]\n{text}\n"), "t").unwrap_err().to_string();
            assert!(e.starts_with(key), "{text}: {e}");
        }
        let e = parse_scene_with_overrides("", "t", &["medium.albedo=nan".into()]).unwrap_err().to_string();
        assert!(e.contains("medium.albedo"), "{e}");
    }

    #[test]
    fn an_override_of_one_pair_rewrites_a_scene_of_the_other() {
        let file = "[medium]\nsigma_a = 0.5\nsigma_s = 1.5\n";
        // albedo on sigma_a / sigma_s: extinction 2 kept, the split changes.
        let s = parse_scene_with_overrides(file, "t", &["medium.albedo=0.25".into()]).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(1.5), Rgb::grey(0.5)));
        // sigma_t on it: albedo 0.75 kept.
        let s = parse_scene_with_overrides(file, "t", &["medium.sigma_t=4".into()]).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(1.0), Rgb::grey(3.0)));
        // Both keys of the other pair, one after the other.
        let o = ["medium.sigma_t=4".into(), "medium.albedo=0.5".into()];
        let s = parse_scene_with_overrides(file, "t", &o).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(2.0), Rgb::grey(2.0)));
        // sigma_a on a scene of sigma_t / albedo keeps its sigma_s.
        let file = "[medium]\nsigma_t = 2\nalbedo = 0.75\n";
        let s = parse_scene_with_overrides(file, "t", &["medium.sigma_a=0.25".into()]).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(0.25), Rgb::grey(1.5)));
        // An empty scene (the default sigma_a 0.5 and sigma_s 1): extinction 1.5 kept.
        let s = parse_scene_with_overrides("", "t", &["medium.albedo=1".into()]).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(0.0), Rgb::grey(1.5)));
        // A scene in memory (the viewer's apply_overrides) the same way.
        let s = crate::scene::load::apply_overrides(&s, &["medium.albedo=0.5".into()]).unwrap();
        assert_eq!((s.medium.sigma_a, s.medium.sigma_s), (Rgb::grey(0.75), Rgb::grey(0.75)));
    }

    #[test]
    fn set_extinction_checks_like_a_file() {
        let mut m = MediumDesc::default();
        m.set_extinction(Rgb::grey(2.0), Rgb::grey(0.5)).unwrap();
        assert_eq!((m.sigma_a, m.sigma_s), (Rgb::grey(1.0), Rgb::grey(1.0)));
        assert_eq!(m.extinction(), (Rgb::grey(2.0), Rgb::grey(0.5)));
        let e = m.set_extinction(Rgb::grey(2.0), Rgb::grey(2.0)).unwrap_err().to_string();
        assert!(e.starts_with("medium.albedo"), "{e}");
    }
}
