//! The first pass of `--figures`: a lesson's [`Plan`], everything but the
//! rendering.
//!
//! How it works: [`plan`] parses and builds the lesson's scene and, for an A/B
//! comparison, each side (one [`BakeCache`] for the three, so a side rebakes
//! only the grids it changes), then each side of its [`FigurePair`] (its own
//! preset, both sides through one cache); names its images
//! ([`crate::lessons::LessonImages`], rendered in the last pass); traces the pinned probe (one ray) for its plot
//! and computes the lesson's own plots, whose names must be file stems; then
//! names every file with its caption, its scene TOML and, for a rendered image,
//! the `volscope render` command that makes it again ([`render_command`]), and
//! refuses two figures of one name. The Markdown list, planned last, is
//! written from the other planned files (`markdown.rs`).

use super::{Figure, FigureError, FigureOptions, INDEX_FILE, lesson_stem, markdown_file};
use crate::lessons::plots::probe_plot;
use crate::lessons::{FigurePair, Lesson, LessonPlot};
use crate::output::Format;
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::Scene;
use crate::scene::load::apply_overrides;
use std::sync::Arc;

/// A scene to render: its description, built, its preset and the `--set`
/// overrides of it that give it.
pub(super) struct Shot {
    /// The preset it starts from.
    pub(super) preset: &'static str,
    /// The scene as described.
    pub(super) scene: Scene,
    /// The scene built.
    pub(super) built: Arc<RenderScene>,
    /// Its preset's overrides.
    pub(super) overrides: Vec<String>,
}

/// Where a file's bytes come from.
#[derive(Clone, Copy)]
pub(super) enum Source {
    /// Shot `i` ([`Plan::shots`]) in a format (exposure and tone map for PNG).
    Shot(usize, Format),
    /// Shots 1 (A, left) and 2 (B, right) side by side.
    Split,
    /// Shots `i` (left) and `i + 1` (right) next to each other, whole.
    Pair(usize),
    /// Image `i` of the lesson's [`crate::lessons::LessonImages`], as PNG.
    Image(usize),
    /// Plot `i` as PNG (`false`) or SVG (`true`).
    Plot(usize, bool),
    /// The list of figures.
    Markdown,
}

/// One planned file.
pub(super) struct Planned {
    /// The file and its caption.
    pub(super) figure: Figure,
    /// What its bytes are made of.
    pub(super) source: Source,
    /// The `volscope render` command that reproduces it, for rendered images.
    pub(super) command: Option<String>,
}

/// Everything of a lesson's figures but the rendering.
pub(super) struct Plan<'l> {
    /// The lesson.
    pub(super) lesson: &'l Lesson,
    /// The lesson's scene, then A and B when it compares, then the two sides
    /// of its figure pair when it has one.
    pub(super) shots: Vec<Shot>,
    /// The probe plot and the lesson's own.
    pub(super) plots: Vec<LessonPlot>,
    /// Every file, the list last.
    pub(super) outputs: Vec<Planned>,
}

/// A plot name is a file stem: letters, digits and `_`.
fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `volscope render` reproducing `shot` at the options' size into `file`.
fn render_command(shot: &Shot, options: &FigureOptions, file: &str) -> String {
    let quote = |s: &str| {
        if s.chars().all(|c| c.is_ascii_alphanumeric() || "._-=/,:".contains(c)) {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', r"'\''"))
        }
    };
    let mut c = format!("volscope render --preset {}", quote(shot.preset));
    for o in &shot.overrides {
        c.push_str(&format!(" --set {}", quote(o)));
    }
    let s = options.size_px;
    c.push_str(&format!(" --width {s} --height {s} --spp {} --backend cpu --out {}", options.frames, quote(file)));
    c
}

/// The two sides of lesson `n`'s figure `pair`, built through one cache.
fn pair_shots(n: u32, pair: &FigurePair) -> Result<Vec<Shot>, FigureError> {
    if !valid_name(pair.name) {
        return Err(FigureError::PlotName { lesson: n, name: pair.name.to_string() });
    }
    let mut cache = BakeCache::default();
    let mut shots = Vec::new();
    for overrides in [pair.sides.a, pair.sides.b] {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let err =
            |source: crate::LoadError| FigureError::Scene { lesson: n, preset: pair.preset, source: Box::new(source) };
        let scene = crate::SceneSource::preset(pair.preset).describe(&o).map_err(err)?;
        let built =
            RenderScene::build_cached(&scene, &crate::AssetSource::Embedded, &mut cache).map_err(|e| err(e.into()))?;
        shots.push(Shot { preset: pair.preset, scene, built: Arc::new(built), overrides: o });
    }
    Ok(shots)
}

/// Plans `lesson`'s figures: builds its scenes, computes its plots and names
/// every file (the module's first pass in `figures/mod.rs`).
pub(super) fn plan<'l>(lesson: &'l Lesson, options: &FigureOptions) -> Result<Plan<'l>, FigureError> {
    let n = lesson.number;
    let size = options.size_px;
    let scene_err =
        |source: crate::LoadError| FigureError::Scene { lesson: n, preset: lesson.preset, source: Box::new(source) };
    let scene = lesson.scene().map_err(scene_err)?;
    // One cache for the lesson's builds: A and B rebake only what they change.
    let mut cache = BakeCache::default();
    let assets = crate::AssetSource::Embedded;
    let built = Arc::new(RenderScene::build_cached(&scene, &assets, &mut cache).map_err(|e| scene_err(e.into()))?);
    let base: Vec<String> = lesson.overrides.iter().map(|s| s.to_string()).collect();
    let preset = lesson.preset;
    let mut shots = vec![Shot { preset, scene: scene.clone(), built: built.clone(), overrides: base.clone() }];
    if let Some(c) = &lesson.compare {
        for (side, overrides) in [('A', c.a), ('B', c.b)] {
            let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
            let err =
                |source| FigureError::Compare { lesson: n, side, overrides: o.join(" "), source: Box::new(source) };
            let s = apply_overrides(&scene, &o).map_err(err)?;
            let b = RenderScene::build_cached(&s, &assets, &mut cache).map_err(err)?;
            let overrides = base.iter().chain(&o).cloned().collect();
            shots.push(Shot { preset, scene: s, built: Arc::new(b), overrides });
        }
    }
    let pair_at = shots.len();
    if let Some(pair) = &lesson.figure_pair {
        shots.extend(pair_shots(n, pair)?);
    }
    let mut plots = Vec::new();
    if let Some(probe) =
        lesson.probe_pixel(size, size).and_then(|(x, y)| crate::probe::probe_pixel(&built, x, y, size, size))
    {
        plots.push(probe_plot(&probe));
    }
    plots.extend((lesson.plots)(&built));
    for p in &plots {
        if !valid_name(p.name) {
            return Err(FigureError::PlotName { lesson: n, name: p.name.to_string() });
        }
    }

    let stem = lesson_stem(n);
    let toml = |s: &Scene, file: &str| {
        s.to_toml().map_err(|e| FigureError::Toml { lesson: n, file: file.to_string(), message: e.to_string() })
    };
    let render_note = format!("{size} x {size} px, {} frames on the CPU", options.frames);
    let mut outputs = Vec::new();
    let shot_file = |outputs: &mut Vec<Planned>, i: usize, file: String, format: Format, caption: String| {
        let shot: &Shot = &shots[i];
        let figure = Figure { scene_toml: Some(toml(&shot.scene, &file)?), caption, file: file.clone() };
        let command = Some(render_command(shot, options, &file));
        outputs.push(Planned { figure, source: Source::Shot(i, format), command });
        Ok::<(), FigureError>(())
    };
    let overrides_note = if lesson.overrides.is_empty() {
        String::new()
    } else {
        format!(" with {}", lesson.overrides.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", "))
    };
    let exposure =
        |s: &Shot| format!("exposure {} stops, tone map {:?}", s.scene.display.exposure, s.scene.display.tonemap);
    shot_file(
        &mut outputs,
        0,
        format!("{stem}.png"),
        Format::Png,
        format!(
            "Lesson {n}, {}: the lesson's scene (preset `{}`{overrides_note}), {render_note}, {}.",
            lesson.title,
            lesson.preset,
            exposure(&shots[0])
        ),
    )?;
    shot_file(
        &mut outputs,
        0,
        format!("{stem}.exr"),
        Format::Exr,
        format!("Lesson {n}: the same image as linear radiance (OpenEXR, 32-bit float), {render_note}."),
    )?;
    if let Some(c) = &lesson.compare {
        for (i, side, label, o) in [(1, 'A', c.a_label, c.a), (2, 'B', c.b_label, c.b)] {
            let set = o.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ");
            let caption = format!(
                "Lesson {n}, {side}: {label} (the lesson's scene with {set}), {render_note}, {}.",
                exposure(&shots[i])
            );
            shot_file(&mut outputs, i, format!("{stem}_{}.png", side.to_ascii_lowercase()), Format::Png, caption)?;
        }
        outputs.push(Planned {
            figure: Figure {
                file: format!("{stem}_ab.png"),
                caption: format!(
                    "Lesson {n}, split screen: A, {} (left half, `{stem}_a.png`) against B, {} (right half, \
                     `{stem}_b.png`), a white column between.",
                    c.a_label, c.b_label
                ),
                scene_toml: None,
            },
            source: Source::Split,
            command: None,
        });
    }
    if let Some(pair) = &lesson.figure_pair {
        let (name, sides) = (pair.name, &pair.sides);
        for (i, side, label) in [(pair_at, 'a', sides.a_label), (pair_at + 1, 'b', sides.b_label)] {
            let caption = format!(
                "Lesson {n}, {} ({}): {label}, preset `{}` with {}, {render_note} ({} spp), {}.",
                name,
                side.to_ascii_uppercase(),
                pair.preset,
                shots[i].overrides.iter().map(|o| format!("`{o}`")).collect::<Vec<_>>().join(", "),
                options.frames,
                exposure(&shots[i])
            );
            shot_file(&mut outputs, i, format!("{stem}_{name}_{side}.png"), Format::Png, caption)?;
        }
        let caption = format!(
            "Lesson {n}: {}. Left, {} (`{stem}_{name}_a.png`); right, {} (`{stem}_{name}_b.png`); {render_note} \
             ({} spp) each, a white column between.",
            pair.caption, sides.a_label, sides.b_label, options.frames
        );
        let figure = Figure { file: format!("{stem}_{name}.png"), caption, scene_toml: None };
        outputs.push(Planned { figure, source: Source::Pair(pair_at), command: None });
    }
    let main_toml = toml(&scene, &stem)?;
    for (j, (name, caption)) in lesson.images.iter().flat_map(|i| i.names.iter()).enumerate() {
        if !valid_name(name) {
            return Err(FigureError::PlotName { lesson: n, name: name.to_string() });
        }
        let caption = format!("Lesson {n}: {caption}, {render_note}, {}.", exposure(&shots[0]));
        let figure = Figure { file: format!("{stem}_{name}.png"), caption, scene_toml: Some(main_toml.clone()) };
        outputs.push(Planned { figure, source: Source::Image(j), command: None });
    }
    for (i, p) in plots.iter().enumerate() {
        for svg in [false, true] {
            let ext = if svg { "svg" } else { "png" };
            let caption = format!(
                "Lesson {n}: {} ({}, computed from the lesson's scene{})",
                p.chart.title,
                if svg { "SVG" } else { "PNG" },
                if p.name == "probe" { format!(" at {size} x {size} px") } else { String::new() }
            );
            outputs.push(Planned {
                figure: Figure {
                    file: format!("{stem}_{}.{ext}", p.name),
                    caption,
                    scene_toml: Some(main_toml.clone()),
                },
                source: Source::Plot(i, svg),
                command: None,
            });
        }
    }
    let md = markdown_file(n);
    for (i, o) in outputs.iter().enumerate() {
        let f = &o.figure.file;
        if *f == md || f == INDEX_FILE || outputs[..i].iter().any(|p| p.figure.file == *f) {
            return Err(FigureError::Duplicate(f.clone()));
        }
    }
    outputs.push(Planned {
        figure: Figure {
            file: md,
            caption: format!("Lesson {n}: this list of figures, with the scene of each image"),
            scene_toml: None,
        },
        source: Source::Markdown,
        command: None,
    });
    Ok(Plan { lesson, shots, plots, outputs })
}
