//! Reading scene text and applying `--set key.path=value` overrides.
//!
//! How it works: the text is first deserialised straight into [`Scene`] so that a
//! typo or a wrong type is reported with the line and column `toml` knows. Overrides
//! are then applied to the parsed TOML table (creating sub-tables as needed) and the
//! table is deserialised again, so an override can reach every key a file can hold
//! and is checked by exactly the same rules.

use super::Scene;
use crate::error::SceneError;

/// Parses scene TOML. `origin` names the text in messages (a path or a preset name).
pub fn parse_scene(text: &str, origin: &str) -> Result<Scene, SceneError> {
    let scene: Scene =
        toml::from_str(text).map_err(|e| SceneError::Parse { origin: origin.to_owned(), message: e.to_string() })?;
    let (m, r) = (&scene.medium, &scene.render);
    if r.exposure.is_none() && r.tonemap.is_none() && m.sigma_t.is_none() && m.albedo.is_none() {
        return Ok(scene);
    }
    let table: toml::Table =
        toml::from_str(text).map_err(|e| SceneError::Parse { origin: origin.to_owned(), message: e.to_string() })?;
    finish(scene, &table)
}

/// What a scene read from `written` needs after serde: the old display keys
/// moved, sigma_t and albedo turned into sigma_a and sigma_s.
fn finish(scene: Scene, written: &toml::Table) -> Result<Scene, SceneError> {
    let mut scene = move_old_display_keys(scene, written)?;
    super::extinction::resolve(&mut scene, written)?;
    Ok(scene)
}

/// `render.exposure` and `render.tonemap`, the old names of `display.exposure`
/// and `display.tonemap`, moved to `[display]`; `written` is the TOML the scene
/// came from. A scene that gives both names of one key with different values
/// is refused: neither can be taken as the one the user meant.
fn move_old_display_keys(mut scene: Scene, written: &toml::Table) -> Result<Scene, SceneError> {
    let given = |key: &str| written.get("display").and_then(|d| d.get(key)).is_some();
    if let Some(e) = scene.render.exposure.take() {
        if given("exposure") && scene.display.exposure != e {
            return Err(SceneError::invalid(
                "render.exposure",
                e,
                format!(
                    "is the old name of display.exposure, which the scene also sets (to {}): keep display.exposure",
                    scene.display.exposure
                ),
            ));
        }
        scene.display.exposure = e;
    }
    if let Some(t) = scene.render.tonemap.take() {
        if given("tonemap") && scene.display.tonemap != t {
            return Err(SceneError::invalid(
                "render.tonemap",
                t,
                format!(
                    "is the old name of display.tonemap, which the scene also sets (to {:?}): keep display.tonemap",
                    scene.display.tonemap
                ),
            ));
        }
        scene.display.tonemap = t;
    }
    Ok(scene)
}

/// Parses scene TOML and applies `overrides`, each `key.path=value` where value is
/// TOML (`0.3`, `[1, 0, 0]`, `true`, `{ kind = "noise" }`) or a bare word taken as a
/// string (`render.march=backward`).
pub fn parse_scene_with_overrides(text: &str, origin: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    let scene = parse_scene(text, origin)?;
    if overrides.is_empty() {
        return Ok(scene);
    }
    let base: toml::Table =
        toml::from_str(text).map_err(|e| SceneError::Parse { origin: origin.to_owned(), message: e.to_string() })?;
    let mut table = base.clone();
    for o in overrides {
        apply_override(&mut table, o)?;
    }
    let scene = toml::Value::Table(table.clone()).try_into().map_err(|e: toml::de::Error| {
        // A misspelt name already has serde's best message; look further only
        // where the type was wrong.
        let named = (!e.message().starts_with("unknown variant")).then(|| named_choice_error(&base, overrides));
        let (setting, message) = named.flatten().unwrap_or_else(|| (overrides.join(" "), e.message().to_owned()));
        SceneError::Override { setting, message }
    })?;
    finish(scene, &table)
}

/// For overrides that failed: the one that gave a number or a boolean to a key
/// that takes a name (`render.tonemap=1`), with the names it takes. serde's
/// own message there ("invalid type: unit variant, expected string only")
/// names neither; the same value given as a word gets the list of choices.
fn named_choice_error(base: &toml::Table, overrides: &[String]) -> Option<(String, String)> {
    overrides.iter().find_map(|o| {
        let (key, raw) = o.split_once('=')?;
        if parse_value(raw.trim()).ok()?.is_str() {
            return None;
        }
        let as_word = format!("{key}={:?}", raw.trim());
        // The retried override alone on the file: another override's wrong
        // type or misspelt name, which the table may check first (tables are
        // checked in key order), must not hide or take this one's refusal.
        let mut table = base.clone();
        apply_override(&mut table, &as_word).ok()?;
        let e = toml::Value::Table(table).try_into::<Scene>().err()?;
        // Only the retried value's own refusal.
        let own = format!("unknown variant `{}`", raw.trim());
        e.message().starts_with(&own).then(|| (o.clone(), e.message().to_owned()))
    })
}

/// Applies one override to a scene already in memory (the viewer uses this too).
pub fn apply_overrides(scene: &Scene, overrides: &[String]) -> Result<Scene, SceneError> {
    let text =
        scene.to_toml().map_err(|e| SceneError::Override { setting: overrides.join(" "), message: e.to_string() })?;
    parse_scene_with_overrides(&text, "current scene", overrides)
}

fn apply_override(table: &mut toml::Table, setting: &str) -> Result<(), SceneError> {
    let bad = |message: &str| SceneError::Override { setting: setting.to_owned(), message: message.to_owned() };
    let (path, raw) = setting.split_once('=').ok_or_else(|| bad("expected KEY=VALUE"))?;
    let mut keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    // The old names of the display keys set the new ones: an override wins
    // over the file, whichever name either uses.
    if let ["render", key @ ("exposure" | "tonemap")] = keys[..] {
        keys = vec!["display", key];
    }
    if keys.iter().any(|k| k.is_empty()) {
        return Err(bad("empty key in the path"));
    }
    let value = parse_value(raw.trim()).map_err(|m| bad(&m))?;
    let (last, parents) = keys.split_last().ok_or_else(|| bad("empty key"))?;
    // A key of sigma_t / albedo on a medium of sigma_a / sigma_s (or the reverse).
    if parents == ["medium"] {
        super::extinction::rewrite_for_override(table, last);
    }
    let mut node = table;
    for k in parents {
        let entry = node.entry(k.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            // `medium.density.frequency=3` on a constant density: start a table.
            *entry = toml::Value::Table(toml::Table::new());
        }
        node = entry.as_table_mut().ok_or_else(|| bad("not a table"))?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}

/// One TOML value, a number TOML cannot hold as such, or a bare word.
fn parse_value(raw: &str) -> Result<toml::Value, String> {
    // A line break would let the rest of VALUE become keys of its own (or be
    // dropped unchecked): `medium.g=0.5<newline>medium.g=5`.
    if raw.contains(['\n', '\r']) {
        return Err(format!("{raw:?}: a value must be on one line"));
    }
    let doc = format!("v = {raw}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) if t.len() == 1 => t.remove("v").ok_or_else(|| format!("{raw:?} is not a value")),
        Ok(_) => Err(format!("{raw:?} is more than one value")),
        // An integer beyond i64 (`--set render.exposure=10000000000000000000`)
        // is a number all the same: a float, checked by the key's range.
        // Only integer syntax: other words Rust reads as floats (`007`,
        // `Infinity`, `.5`) stay the bare words they were.
        Err(_) if is_big_integer(raw) => raw.parse::<f64>().map(toml::Value::Float).map_err(|e| e.to_string()),
        Err(_) => Ok(toml::Value::String(raw.to_owned())),
    }
}

/// `[+-]digits` with no leading zero (TOML's integer form): TOML refused it,
/// so it is beyond i64.
fn is_big_integer(raw: &str) -> bool {
    let digits = raw.strip_prefix(['+', '-']).unwrap_or(raw);
    !digits.is_empty() && !digits.starts_with('0') && digits.bytes().all(|b| b.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DensityDesc, March, Rgb};

    #[test]
    fn empty_text_is_the_default_scene() {
        assert_eq!(parse_scene("", "t").unwrap(), Scene::default());
    }

    #[test]
    fn parse_errors_name_line_and_column() {
        let e = parse_scene("[medium]\nsigma_a = 0.5\nsigma_z = 1\n", "x.toml").unwrap_err().to_string();
        assert!(e.contains("x.toml") && e.contains("line 3") && e.contains("sigma_z"), "{e}");
        let e = parse_scene("[camera\n", "y.toml").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
    }

    #[test]
    fn overrides_reach_nested_keys() {
        let s = parse_scene_with_overrides(
            "",
            "t",
            &[
                "medium.sigma_a=0.3".into(),
                "medium.sigma_s=[1, 2, 3]".into(),
                "render.march=backward".into(),
                "medium.density.kind=noise".into(),
                "medium.density.frequency=4".into(),
                "camera.fov_y_deg = 30".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.medium.sigma_a, Rgb::grey(0.3));
        assert_eq!(s.medium.sigma_s, Rgb([1.0, 2.0, 3.0]));
        assert_eq!(s.render.march, March::Backward);
        assert_eq!(s.camera.fov_y_deg, 30.0);
        let DensityDesc::Noise(n) = s.medium.density else { panic!("{:?}", s.medium.density) };
        assert_eq!(n.frequency, 4.0);
    }

    #[test]
    fn the_old_display_keys_still_read_and_set_the_new_ones() {
        use crate::scene::Tonemap;
        let old = parse_scene("[render]\nexposure = 1.5\ntonemap = \"reinhard\"\n", "t").unwrap();
        assert_eq!((old.display.exposure, old.display.tonemap), (1.5, Tonemap::Reinhard));
        assert_eq!((old.render.exposure, old.render.tonemap), (None, None));
        // Written back, only the new names appear.
        let text = old.to_toml().unwrap();
        assert!(text.contains("[display]") && !text.contains("[render]\nexposure"), "{text}");
        assert_eq!(parse_scene(&text, "t").unwrap(), old);
        // Both names with one value: fine; with two: refused, naming both.
        let same = "[render]\nexposure = 2.0\n[display]\nexposure = 2.0\n";
        assert_eq!(parse_scene(same, "t").unwrap().display.exposure, 2.0);
        let e = parse_scene("[render]\nexposure = 1.0\n[display]\nexposure = 2.0\n", "t").unwrap_err().to_string();
        assert!(e.contains("render.exposure") && e.contains("display.exposure"), "{e}");
        let e = parse_scene("[render]\ntonemap = \"clamp\"\n[display]\ntonemap = \"reinhard\"\n", "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("render.tonemap") && e.contains("display.tonemap"), "{e}");
        // An override by the old name sets the new key, over what the file says.
        let s = parse_scene_with_overrides("[display]\nexposure = 2.0\n", "t", &["render.exposure=-1".into()]).unwrap();
        assert_eq!(s.display.exposure, -1.0);
        let s = parse_scene_with_overrides("", "t", &["display.tonemap=reinhard".into()]).unwrap();
        assert_eq!(s.display.tonemap, Tonemap::Reinhard);
    }

    #[test]
    fn a_number_for_a_named_choice_lists_the_names() {
        for (o, names) in
            [("render.tonemap=1", "`clamp` or `reinhard`"), ("render.march=true", "`forward` or `backward`")]
        {
            let e = parse_scene_with_overrides("", "t", &["render.steps=8".into(), o.into()]).unwrap_err().to_string();
            assert!(e.contains(o) && e.contains(names) && !e.contains("render.steps"), "{e}");
        }
        // A misspelt name beside a number is blamed on the name, not the number.
        for order in
            [["render.tonemap=reinhardt", "render.exposure=1"], ["render.exposure=1", "render.tonemap=reinhardt"]]
        {
            let o: Vec<String> = order.iter().map(|s| s.to_string()).collect();
            let e = parse_scene_with_overrides("", "t", &o).unwrap_err().to_string();
            assert!(e.contains("`reinhardt`") && !e.contains("unknown variant `1`"), "{e}");
        }
        // Two wrong types: the first is named.
        let o: Vec<String> = vec!["render.march=2".into(), "render.tonemap=1".into()];
        let e = parse_scene_with_overrides("", "t", &o).unwrap_err().to_string();
        assert!(e.contains("`forward` or `backward`"), "{e}");
        // Other type errors keep serde's message.
        let e = parse_scene_with_overrides("", "t", &["render.jitter=2".into()]).unwrap_err().to_string();
        assert!(e.contains("expected a boolean"), "{e}");
    }

    #[test]
    fn overrides_are_checked_like_files() {
        for bad in [
            "medium.sigma_q=1",
            "render.steps=-3",
            "render=3",
            "nokey",
            "render..steps=1",
            "medium.g=0.5\nmedium.g=5",
            "medium.sigma_a=1\nrender.steps=0",
            "medium.g=0.5\r\n[anything]\nx=nan",
        ] {
            assert!(parse_scene_with_overrides("", "t", &[bad.into()]).is_err(), "{bad}");
        }
    }

    #[test]
    fn integers_beyond_i64_are_numbers_not_words() {
        // `--set render.exposure=1e19` written out; its range is checked later.
        let s = parse_scene_with_overrides("", "t", &["display.exposure=10000000000000000000".into()]).unwrap();
        assert_eq!(s.display.exposure, 1e19);
        let e = parse_scene_with_overrides("", "t", &["render.steps=100000000000000000000".into()]).unwrap_err();
        assert!(!e.to_string().contains("string"), "{e}");
        // Words Rust would read as floats stay words (a grid may be named "007").
        for word in ["007", "Infinity", ".5", "1."] {
            let v = parse_value(word).unwrap();
            assert_eq!(v, toml::Value::String(word.into()), "{word}");
        }
    }

    #[test]
    fn saved_scenes_read_back_identically() {
        let s = parse_scene_with_overrides(
            "",
            "t",
            &["medium.emission=[1, 0.5, 0]".into(), "medium.density={ kind = \"noise\", seed = 7 }".into()],
        )
        .unwrap();
        let back = parse_scene(&s.to_toml().unwrap(), "saved").unwrap();
        assert_eq!(back, s);
    }
}
