//! The course: guided lessons, egui-demo style, each data plus a live check in
//! a file of its own, and [`LESSONS`], the one list that registers them in the
//! order the subject is learnt. Nothing here draws: the viewer's Lessons panel
//! shows a lesson and `volscope lesson --figures` writes its figures.
//!
//! How it works: a [`Lesson`] names its scene (a preset plus `--set`-style
//! overrides, parsed as the CLI does), where to pin the ray probe, its text and
//! "what to try" list, the controls it introduces, an optional A/B comparison,
//! its figures ([`plots`]), an optional pair of pictures for slides from
//! another scene ([`FigurePair`]), optional images made from one render of its
//! scene ([`LessonImages`]: lesson 13's order layers) and a check. A [`LessonSession`] ([`session`]) is
//! one open lesson in the viewer: once the latest job has a full-resolution
//! image (and again for each new probe, or as the frames double for a check
//! that reads them) it hands the check a [`CheckInput`] (the scene being
//! rendered, the linear mean, the frames, the pinned probe) on a thread of its
//! own and keeps the [`CheckResult`]; it also runs the A/B split screen. The
//! checks render small comparison images through the helpers of [`checks`].
//! [`figures`] renders a lesson's figures headless for slides. The renderer
//! knows nothing of lessons.
//!
//! To add a lesson: write `<name>.rs` with a `pub const LESSON: Lesson`, declare
//! the module below and add one line to [`LESSONS`].

mod absorption;
mod banding;
pub mod checks;
pub mod figures;
mod furnace;
mod grids;
mod heterogeneous;
mod inscattering;
mod marching;
mod orders;
mod phase;
pub mod plots;
pub mod session;
mod simulation;
mod stochastic;
mod stopping;
mod subsegments;
mod tradeoff;

pub use checks::{
    max_relative_difference, mean_and_standard_error, mean_over, relative_rmse, render_variant, render_with,
    volume_pixels,
};
pub use plots::{LessonPlot, phase_polar_plot, probe_plot};
pub use session::{AbProgress, AbStep, LessonError, LessonSession, OnScreen, Opening, SplitState};

use crate::output::RgbImage;
use crate::probe::Probe;
use crate::render_scene::RenderScene;
use crate::scene::Scene;

/// Every lesson, in the order the subject is learnt (numbers increase from 1).
pub static LESSONS: &[Lesson] = &[
    absorption::LESSON,
    subsegments::LESSON,
    inscattering::LESSON,
    marching::LESSON,
    phase::LESSON,
    banding::LESSON,
    stopping::LESSON,
    heterogeneous::LESSON,
    grids::LESSON,
    tradeoff::LESSON,
    stochastic::LESSON,
    furnace::LESSON,
    orders::LESSON,
    simulation::LESSON,
];

/// Every lesson, in order ([`LESSONS`]).
pub fn all() -> &'static [Lesson] {
    LESSONS
}

/// The lesson numbered `number`, if there is one.
pub fn by_number(number: u32) -> Option<&'static Lesson> {
    LESSONS.iter().find(|l| l.number == number)
}

/// What the running viewer hands a lesson's check.
#[derive(Clone, Copy)]
pub struct CheckInput<'a> {
    /// The scene the image on screen was rendered from.
    pub scene: &'a RenderScene,
    /// The linear mean of the accumulation on screen, when there is one.
    pub mean: Option<&'a RgbImage>,
    /// Frames accumulated in it.
    pub frames: u32,
    /// The pinned probe, computed for this scene, when one is pinned.
    pub probe: Option<&'a Probe>,
    /// The size of the image (width, height) in pixels: the probe's pixel is in it.
    pub image_size: (u32, u32),
}

/// What a check found: one line of text and whether the lesson's point holds.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckResult {
    /// One line: the figures measured.
    pub text: String,
    /// The lesson's point holds.
    pub pass: bool,
}

impl CheckResult {
    /// A result of `text` that passes when `pass`.
    pub fn new(pass: bool, text: impl Into<String>) -> Self {
        Self { text: text.into(), pass }
    }
}

/// A lesson: its text, its scene and its live check.
pub struct Lesson {
    /// Its place in the course, from 1.
    pub number: u32,
    /// A short title.
    pub title: &'static str,
    /// The explanation, in paragraphs separated by blank lines.
    pub text: &'static str,
    /// The formula, in Unicode, shown in the monospace font (the default fonts
    /// have no subscript letters: write `σ_t`; `⌈⌉` and `←` only here, the
    /// proportional font lacks them).
    pub formula: &'static str,
    /// Things to change and what to watch.
    pub what_to_try: &'static [&'static str],
    /// The embedded preset the scene starts from.
    pub preset: &'static str,
    /// `--set`-style overrides of the preset (`medium.sigma_s=0`).
    pub overrides: &'static [&'static str],
    /// Where the probe is pinned, as fractions (x, y) of the image's width and
    /// height (resolution-independent); `None` leaves it unpinned.
    pub probe_at: Option<(f32, f32)>,
    /// The live check: `None` while it has nothing to measure yet. It runs on a
    /// thread of its own, once per image generation and probe (and as the frames
    /// double when [`Self::reads_accumulation`]).
    pub check: fn(&CheckInput<'_>) -> Option<CheckResult>,
    /// The check reads the accumulation ([`CheckInput::mean`]), so it runs again
    /// each time the frame count doubles.
    pub reads_accumulation: bool,
    /// The scene keys of the controls the lesson introduces, as `--set` names
    /// them (`medium.sigma_a`, `render.steps`): the panel highlights them and
    /// folds away the sections that hold none.
    pub controls: &'static [&'static str],
    /// A split-screen comparison of two settings, when the lesson makes one.
    pub compare: Option<AbCompare>,
    /// Two pictures of another scene that `--figures` writes side by side,
    /// when the lesson's own scene cannot show its point in a still image.
    pub figure_pair: Option<FigurePair>,
    /// The lesson's own figures of its scene (the phase function's polar plot),
    /// beyond the probe plot every lesson with a probe has.
    pub plots: fn(&RenderScene) -> Vec<LessonPlot>,
    /// Images made from one CPU render of the lesson's scene that `--figures`
    /// writes beside its picture (lesson 13's order layers), when it has them.
    pub images: Option<LessonImages>,
}

/// Images that one CPU render of a lesson's scene gives beyond its plain
/// picture (the order layers of lesson 13, its raw | denoised split), which
/// `--figures` writes as `lesson_NN_<name>.png` with the scene's exposure and
/// tone map.
#[derive(Clone, Copy, Debug)]
pub struct LessonImages {
    /// Each image's name (letters, digits and `_`; it names the file) and
    /// caption, in the order [`Self::render`] returns them.
    pub names: &'static [(&'static str, &'static str)],
    /// Renders the scene at `size_px` x `size_px` for `frames` frames on the
    /// CPU and returns one linear image per name.
    pub render: fn(scene: &RenderScene, size_px: u32, frames: u32) -> Vec<RgbImage>,
}

/// Two settings shown side by side: A on the left half, B on the right, each
/// `--set`-style overrides of the lesson's scene.
#[derive(Clone, Copy, Debug)]
pub struct AbCompare {
    /// What A is, in a few words.
    pub a_label: &'static str,
    /// A's overrides.
    pub a: &'static [&'static str],
    /// What B is, in a few words.
    pub b_label: &'static str,
    /// B's overrides.
    pub b: &'static [&'static str],
}

/// Two settings of one preset, rendered by `--figures` side by side (A left,
/// B right): the picture that teaches a lesson whose own scene is, by design,
/// no picture (the white furnace is flat grey where it is right).
#[derive(Clone, Copy, Debug)]
pub struct FigurePair {
    /// Names the files: `lesson_NN_<name>.png` (the pair), `_<name>_a.png`
    /// and `_<name>_b.png` (each side); letters, digits and `_`.
    pub name: &'static str,
    /// What the pair shows, in a sentence (its caption).
    pub caption: &'static str,
    /// The embedded preset both sides start from.
    pub preset: &'static str,
    /// The two settings, each as overrides of the preset.
    pub sides: AbCompare,
}

/// A lesson without figures of its own.
pub fn no_plots(_: &RenderScene) -> Vec<LessonPlot> {
    Vec::new()
}

impl Lesson {
    /// The lesson's scene: its preset with its overrides.
    pub fn scene(&self) -> Result<Scene, crate::LoadError> {
        let overrides: Vec<String> = self.overrides.iter().map(|s| s.to_string()).collect();
        crate::SceneSource::preset(self.preset).describe(&overrides)
    }

    /// The pixel to pin in a `width` x `height` image, if the lesson pins one.
    pub fn probe_pixel(&self, width: u32, height: u32) -> Option<(u32, u32)> {
        let (fx, fy) = self.probe_at?;
        let at = |f: f32, n: u32| ((f * n as f32) as u32).min(n.saturating_sub(1));
        Some((at(fx, width), at(fy, height)))
    }

    /// "N. Title", as the list shows it.
    pub fn label(&self) -> String {
        format!("{}. {}", self.number, self.title)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AssetSource;

    /// The characters of `text` that the default fonts of `font` cannot draw
    /// (egui panics on a missing glyph).
    fn missing_glyphs(ctx: &egui::Context, font: &egui::FontId, text: &str) -> String {
        let mut missing: Vec<char> =
            ctx.fonts_mut(|f| text.chars().filter(|c| *c != '\n' && !f.has_glyph(font, *c)).collect());
        missing.dedup();
        missing.into_iter().collect()
    }

    #[test]
    fn the_default_fonts_draw_every_character_of_every_lesson() {
        let ctx = egui::Context::default();
        // The fonts load on the first frame; its texture upload is not wanted.
        ctx.run_ui(Default::default(), |_| {}).textures_delta.clear();
        let (body, mono) = (egui::FontId::proportional(14.0), egui::FontId::monospace(14.0));
        for l in all() {
            let mut texts: Vec<(&str, &egui::FontId)> = vec![(l.title, &body), (l.text, &body), (l.formula, &mono)];
            texts.extend(l.what_to_try.iter().map(|t| (*t, &body)));
            if let Some(ab) = &l.compare {
                texts.extend([(ab.a_label, &body), (ab.b_label, &body)]);
            }
            for (text, font) in texts {
                let missing = missing_glyphs(&ctx, font, text);
                assert!(missing.is_empty(), "{}: no glyph for {missing:?} ({font:?}) in {text:?}", l.label());
            }
        }
    }

    #[test]
    fn numbers_increase_from_one_and_are_unique() {
        let numbers: Vec<u32> = all().iter().map(|l| l.number).collect();
        assert_eq!(numbers.first(), Some(&1));
        assert!(numbers.windows(2).all(|w| w[0] < w[1]), "{numbers:?}");
    }

    #[test]
    fn every_scene_builds_and_every_check_passes_on_its_own_scene() {
        for l in all() {
            let scene = l.scene().unwrap_or_else(|e| panic!("{}: {e}", l.label()));
            let built = RenderScene::build(&scene, &AssetSource::Embedded).unwrap();
            let (w, h) = (48, 48);
            let mean = crate::backend::cpu::render_image(std::sync::Arc::new(built.clone()), w, h, 4);
            let probe = l.probe_pixel(w, h).and_then(|(x, y)| crate::probe::probe_pixel(&built, x, y, w, h));
            let input =
                CheckInput { scene: &built, mean: Some(&mean), frames: 4, probe: probe.as_ref(), image_size: (w, h) };
            let r = (l.check)(&input).unwrap_or_else(|| panic!("{}: no result", l.label()));
            eprintln!("{}: {}", l.label(), r.text);
            assert!(r.pass, "{}: {}", l.label(), r.text);
        }
    }
}
