//! A lesson session: the lesson open in the viewer, its live check and its A/B
//! split screen. The viewer tells it what it has on screen and does what it
//! answers; nothing here draws.
//!
//! How it works:
//!
//! - [`LessonSession::open`] makes a lesson the open one and returns its scene
//!   and where to pin the probe ([`Opening`]); [`LessonSession::close`] forgets
//!   it (the viewer calls it whenever another scene is loaded).
//! - The check: [`LessonSession::frame_shown`] looks at the image on screen
//!   ([`OnScreen`]). Once the latest job has a full-resolution image, it runs the
//!   open lesson's check on a thread of its own (a check may render comparison
//!   images, and the window must not wait), once per job generation and probe
//!   computation (and, for a check that reads the accumulation, each time the
//!   frame count doubles and at the job's last frame): the [`CheckKey`]. One
//!   check runs at a time; [`LessonSession::poll_check`] takes its result, and a
//!   result for a lesson closed meanwhile is dropped.
//! - The split screen, a small state machine: [`LessonSession::start_ab`] applies
//!   A's overrides to the scene being edited and waits for A
//!   ([`AbStep::RenderA`]); [`LessonSession::advance_ab`], called every frame,
//!   waits until A's mean holds [`AB_FRAMES`] frames of the scene as A, then
//!   hands over that image as the compare reference with B's scene
//!   ([`AbStep::ShowB`]); it gives up with a message ([`AbStep::Failed`]) when
//!   the scene is edited away from A (what renders: exposure and tone map do
//!   not count) or A cannot be rendered. Each step it also notes how far A
//!   has got ([`AbProgress`]: its full-resolution frames, or its preview), and
//!   once B shows, how many frames A was stored with.
//!   [`LessonSession::split_state`] says where it stands, for the Lessons panel
//!   and the labels on the image.

use super::{CheckInput, CheckResult, Lesson, all};
use crate::SceneSource;
use crate::output::RgbImage;
use crate::probe::Probe;
use crate::render_scene::RenderScene;
use crate::scene::Scene;
use crate::scene::load::apply_overrides;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};

/// Frames A renders before a lesson's split screen stores it (the GPU
/// reaches them in a blink; on the CPU a second or so at 512x512).
pub const AB_FRAMES: u32 = 16;

/// What a check result was measured on: the job generation, the (generation,
/// pixel) of the probe it read, when it read one, and log2 of the frames for a
/// check that reads the accumulation (`u32::MAX` at the job's last frame; 0 for
/// other checks).
pub type CheckKey = (u64, Option<(u64, (u32, u32))>, u32);

/// A lesson that could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum LessonError {
    /// No lesson has this index in [`all`].
    #[error("there is no lesson at index {0}")]
    NoLesson(usize),
    /// The lesson's scene does not load.
    #[error("lesson {label}: {source}")]
    Scene {
        /// The lesson's "N. Title".
        label: String,
        /// Why.
        #[source]
        source: crate::LoadError,
    },
}

/// What opening a lesson asks of the viewer.
#[derive(Clone, Debug)]
pub struct Opening {
    /// The lesson's scene, to edit and render.
    pub scene: Scene,
    /// Where it comes from (its preset).
    pub source: SceneSource,
    /// The pixel to pin the probe at, in the image size given.
    pub probe_pixel: Option<(u32, u32)>,
}

/// What the viewer has on screen, as far as a lesson reads it.
#[derive(Clone, Copy, Debug)]
pub struct OnScreen<'a> {
    /// The scene the image was rendered from, once one is built.
    pub scene: Option<&'a Arc<RenderScene>>,
    /// The job the image belongs to.
    pub generation: u64,
    /// The latest job sent (an image of an older one is out of date).
    pub latest_generation: u64,
    /// The image is a reduced-resolution preview (while dragging).
    pub preview: bool,
    /// Frames in the linear mean.
    pub frames: u32,
    /// The linear mean of the accumulation, when read back.
    pub mean: Option<&'a Arc<RgbImage>>,
    /// The frame count at which the job stops.
    pub max_frames: u32,
    /// Why the latest job failed, if it did.
    pub error: Option<&'a str>,
    /// The pinned probe, if one is computed.
    pub probe: Option<&'a Probe>,
    /// The (generation, pixel) the probe was computed for.
    pub probe_for: Option<(u64, (u32, u32))>,
    /// The full image's size (width, height) in pixels.
    pub image_size: (u32, u32),
}

/// What the viewer does next for a split screen.
#[derive(Clone, Debug)]
pub enum AbStep {
    /// Nothing.
    Wait,
    /// Drop the compare reference, then edit and render this scene: A.
    RenderA(Scene),
    /// Store `reference` (A) as the compare reference, labelled
    /// `reference_label`; edit and render `b`; turn the split compare mode on
    /// (A left, B right); say `notice`.
    ShowB {
        /// A's image.
        reference: Arc<RgbImage>,
        /// What the reference is, for the compare panel.
        reference_label: String,
        /// B's scene.
        b: Scene,
        /// What the user is told.
        notice: String,
    },
    /// The split screen could not start or was given up: tell the user why.
    Failed(String),
}

/// How far A has got while a split screen waits for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AbProgress {
    /// Full-resolution frames of A on screen (0 while the image is an older
    /// job's or A's preview).
    pub frames: u32,
    /// The frames A is stored at: [`AB_FRAMES`], or the sample limit when lower.
    pub target: u32,
    /// A's reduced-resolution preview is on screen (its first image).
    pub preview: bool,
}

/// Where the open lesson's split screen stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitState {
    /// Not shown.
    Off,
    /// A is rendering, this far; B follows.
    RenderingA(AbProgress),
    /// A on the left, stored at `a_frames` frames; B on the right.
    On {
        /// The frames of A's stored image.
        a_frames: u32,
    },
}

/// A split screen waiting for A.
#[derive(Debug)]
struct PendingAb {
    /// A's scene.
    scene: Scene,
    /// How far its render has got.
    progress: AbProgress,
}

/// A check running on a thread of its own.
#[derive(Debug)]
struct PendingCheck {
    /// What it measures.
    key: CheckKey,
    /// The index of the lesson it checks.
    lesson: usize,
    /// Where its result arrives (`None`: nothing to measure yet).
    result: Receiver<Option<CheckResult>>,
}

/// The lesson open in the viewer, its check and its split screen.
#[derive(Debug, Default)]
pub struct LessonSession {
    /// The index in [`all`] of the open lesson.
    current: Option<usize>,
    /// The open lesson's last check result (`None` also when the last check
    /// had nothing to measure).
    result: Option<CheckResult>,
    /// What the last check measured (set also when it had nothing to measure,
    /// so that it is not run again on the same image).
    checked_for: Option<CheckKey>,
    /// The check running on its thread, if one is.
    pending: Option<PendingCheck>,
    /// A split screen waiting for A to render.
    ab: Option<PendingAb>,
    /// The frames A was stored with, once the split screen shows B.
    shown_ab: Option<u32>,
}

impl LessonSession {
    /// The open lesson, if any.
    pub fn lesson(&self) -> Option<&'static Lesson> {
        self.current.and_then(|i| all().get(i))
    }

    /// The index in [`all`] of the open lesson, if any.
    pub fn index(&self) -> Option<usize> {
        self.current
    }

    /// The open lesson's last check result.
    pub fn result(&self) -> Option<&CheckResult> {
        self.result.as_ref()
    }

    /// A check is running.
    pub fn checking(&self) -> bool {
        self.pending.is_some()
    }

    /// Opens lesson `index` of [`all`] (closing the open one) for an image of
    /// `image_size` pixels: its scene and probe pixel, for the viewer to load.
    /// Nothing changes when its scene does not load.
    pub fn open(&mut self, index: usize, image_size: (u32, u32)) -> Result<Opening, LessonError> {
        let l = all().get(index).ok_or(LessonError::NoLesson(index))?;
        let scene = l.scene().map_err(|source| LessonError::Scene { label: l.label(), source })?;
        self.close();
        self.current = Some(index);
        let probe_pixel = l.probe_pixel(image_size.0, image_size.1);
        Ok(Opening { scene, source: SceneSource::preset(l.preset), probe_pixel })
    }

    /// Closes the open lesson: its check result and a split screen being made
    /// go with it (a check still running finishes and is dropped).
    pub fn close(&mut self) {
        self.current = None;
        self.result = None;
        self.checked_for = None;
        self.ab = None;
        self.shown_ab = None;
    }

    /// Takes the running check's result, if it has arrived.
    pub fn poll_check(&mut self) {
        let Some(pending) = &self.pending else { return };
        let result = match pending.result.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => Some(CheckResult::new(false, "the check stopped without a result")),
        };
        if Some(pending.lesson) == self.current {
            // `None`: nothing to measure on this image (no probe on the volume).
            self.result = result;
            self.checked_for = Some(pending.key);
        }
        self.pending = None;
    }

    /// The viewer shows `shown`: starts the open lesson's check on it, unless
    /// one is running, the image is not the latest job's full-resolution one,
    /// or the check has already measured what it shows. `wake` is called from
    /// the check's thread when the result is ready.
    pub fn frame_shown(&mut self, shown: &OnScreen<'_>, wake: impl Fn() + Send + 'static) {
        if self.pending.is_some() {
            return;
        }
        let (Some(index), Some(l)) = (self.current, self.lesson()) else { return };
        let Some(scene) = shown.scene.cloned() else { return };
        if shown.preview || shown.generation != shown.latest_generation || shown.frames == 0 {
            return;
        }
        let probe = shown.probe.cloned().filter(|_| shown.probe_for.is_some_and(|c| c.0 == shown.generation));
        let frames = shown.frames;
        let frames_bucket = match (l.reads_accumulation, frames >= shown.max_frames) {
            (false, _) => 0,
            (true, true) => u32::MAX,
            (true, false) => frames.ilog2(),
        };
        let key = (shown.generation, probe.as_ref().and(shown.probe_for), frames_bucket);
        if self.checked_for == Some(key) {
            return;
        }
        let (mean, check, image_size) = (shown.mean.cloned(), l.check, shown.image_size);
        let (tx, rx) = std::sync::mpsc::channel();
        let spawned = std::thread::Builder::new().name("lesson check".into()).spawn(move || {
            let input = CheckInput { scene: &scene, mean: mean.as_deref(), frames, probe: probe.as_ref(), image_size };
            // The receiver may be gone (the app closed): nothing to tell then.
            let _ = tx.send(check(&input));
            wake();
        });
        match spawned {
            Ok(_) => self.pending = Some(PendingCheck { key, lesson: index, result: rx }),
            Err(e) => {
                self.result = Some(CheckResult::new(false, format!("could not start the check: {e}")));
                self.checked_for = Some(key);
            }
        }
    }

    /// Starts the open lesson's split screen from `edited`, the scene being
    /// edited: A's scene to render, or why not; nothing without a comparison.
    pub fn start_ab(&mut self, edited: &Scene) -> AbStep {
        let Some(ab) = self.lesson().and_then(|l| l.compare) else { return AbStep::Wait };
        let a: Vec<String> = ab.a.iter().map(|s| s.to_string()).collect();
        self.shown_ab = None;
        match apply_overrides(edited, &a) {
            Ok(scene) => {
                let progress = AbProgress { frames: 0, target: AB_FRAMES, preview: false };
                self.ab = Some(PendingAb { scene: scene.clone(), progress });
                AbStep::RenderA(scene)
            }
            Err(e) => AbStep::Failed(format!("split screen: {e}")),
        }
    }

    /// Takes a split screen waiting for A a step on, with `edited` the scene
    /// being edited and `shown` the image on screen: B once A has settled, a
    /// message when it is given up, else nothing.
    pub fn advance_ab(&mut self, edited: &Scene, shown: &OnScreen<'_>) -> AbStep {
        if self.ab.is_none() {
            return AbStep::Wait;
        }
        let Some(ab) = self.lesson().and_then(|l| l.compare) else {
            self.ab = None;
            return AbStep::Wait;
        };
        let Some(pending) = &mut self.ab else { return AbStep::Wait };
        // Display settings (exposure, tone map) send no job: compare what renders.
        let a = pending.scene.render_part();
        if edited.render_part() != a {
            self.ab = None;
            return AbStep::Failed("Split screen cancelled: the scene changed while A was rendering".into());
        }
        if let Some(e) = shown.error.filter(|_| shown.generation != shown.latest_generation) {
            self.ab = None;
            return AbStep::Failed(format!("Split screen cancelled: A could not be rendered: {e}"));
        }
        let is_a =
            shown.scene.is_some_and(|s| s.scene.render_part() == a) && shown.generation == shown.latest_generation;
        let target = AB_FRAMES.min(shown.max_frames);
        pending.progress = AbProgress {
            frames: if is_a && !shown.preview { shown.frames } else { 0 },
            target,
            preview: is_a && shown.preview,
        };
        let settled = is_a && !shown.preview && shown.frames >= target;
        let Some(reference) = shown.mean.cloned().filter(|_| settled) else { return AbStep::Wait };
        self.ab = None;
        self.shown_ab = Some(shown.frames);
        let b: Vec<String> = ab.b.iter().map(|s| s.to_string()).collect();
        match apply_overrides(edited, &b) {
            Ok(b) => AbStep::ShowB {
                reference,
                reference_label: format!("A: {} ({} spp)", ab.a_label, shown.frames),
                b,
                notice: format!("Split screen: A {} on the left, B {} on the right", ab.a_label, ab.b_label),
            },
            Err(e) => AbStep::Failed(format!("split screen: {e}")),
        }
    }

    /// Gives up a split screen waiting for A, or forgets the one shown.
    pub fn cancel_ab(&mut self) {
        self.ab = None;
        self.shown_ab = None;
    }

    /// Where the split screen stands, `split_shown` when the viewer shows the
    /// split compare mode (on only for the split screen this session made).
    pub fn split_state(&self, split_shown: bool) -> SplitState {
        match (&self.ab, self.shown_ab.filter(|_| split_shown)) {
            (Some(p), _) => SplitState::RenderingA(p.progress),
            (None, Some(a_frames)) => SplitState::On { a_frames },
            _ => SplitState::Off,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AssetSource;

    /// A 16 x 16 full-resolution image of `scene`, one frame of job 1, the latest.
    fn latest<'a>(scene: &'a Arc<RenderScene>, mean: &'a Arc<RgbImage>) -> OnScreen<'a> {
        OnScreen {
            scene: Some(scene),
            generation: 1,
            latest_generation: 1,
            preview: false,
            frames: 1,
            mean: Some(mean),
            max_frames: 4096,
            error: None,
            probe: None,
            probe_for: None,
            image_size: (16, 16),
        }
    }

    /// Lesson 6 (banding) compares jitter off and on.
    fn banding() -> usize {
        all().iter().position(|l| l.number == 6).unwrap()
    }

    #[test]
    fn opening_a_lesson_gives_its_scene_and_probe_and_closing_forgets_it() {
        let mut s = LessonSession::default();
        let o = s.open(0, (48, 48)).unwrap();
        assert_eq!(o.scene, all()[0].scene().unwrap());
        assert_eq!(o.probe_pixel, all()[0].probe_pixel(48, 48));
        assert_eq!(s.lesson().map(|l| l.number), Some(all()[0].number));
        assert!(matches!(s.open(all().len(), (48, 48)), Err(LessonError::NoLesson(_))));
        assert_eq!(s.index(), Some(0), "a failed open leaves the open lesson");
        s.close();
        assert!(s.lesson().is_none() && s.result().is_none());
    }

    #[test]
    fn the_split_screen_renders_a_then_shows_b_or_gives_up_when_edited() {
        let mut s = LessonSession::default();
        let scene = s.open(banding(), (16, 16)).unwrap().scene;
        let AbStep::RenderA(a) = s.start_ab(&scene) else { panic!("no A") };
        assert!(!a.render.jitter);
        let progress = |frames, preview| SplitState::RenderingA(AbProgress { frames, target: AB_FRAMES, preview });
        assert_eq!(s.split_state(false), progress(0, false));
        let built = Arc::new(RenderScene::build(&a, &AssetSource::Embedded).unwrap());
        let mean = Arc::new(crate::backend::cpu::render_image(built.clone(), 16, 16, 1));
        let mut shown = OnScreen { frames: 1, preview: true, ..latest(&built, &mean) };
        assert!(matches!(s.advance_ab(&a, &shown), AbStep::Wait), "A's preview is not stored");
        assert_eq!(s.split_state(false), progress(0, true), "A's preview shows");
        shown = OnScreen { frames: 4, ..latest(&built, &mean) };
        assert!(matches!(s.advance_ab(&a, &shown), AbStep::Wait), "A has too few frames");
        assert_eq!(s.split_state(false), progress(4, false), "A's frames are counted");
        shown.frames = AB_FRAMES;
        let AbStep::ShowB { b, reference_label, .. } = s.advance_ab(&a, &shown) else { panic!("no B") };
        assert!(b.render.jitter && reference_label.contains("16 spp"), "{reference_label}");
        assert_eq!(s.split_state(true), SplitState::On { a_frames: AB_FRAMES });
        assert_eq!(s.split_state(false), SplitState::Off, "the compare mode was turned off");
        let AbStep::RenderA(a) = s.start_ab(&scene) else { panic!("no A") };
        let mut edited = a.clone();
        edited.render.steps += 1;
        assert!(matches!(s.advance_ab(&edited, &shown), AbStep::Failed(m) if m.contains("scene changed")));
        assert_eq!(s.split_state(false), SplitState::Off);
    }

    #[test]
    fn a_check_runs_once_per_image_and_its_result_arrives() {
        let mut s = LessonSession::default();
        let o = s.open(0, (16, 16)).unwrap();
        let built = Arc::new(RenderScene::build(&o.scene, &AssetSource::Embedded).unwrap());
        let mean = Arc::new(crate::backend::cpu::render_image(built.clone(), 16, 16, 1));
        let (x, y) = o.probe_pixel.unwrap();
        let probe = crate::probe::probe_pixel(&built, x, y, 16, 16).unwrap();
        let shown = OnScreen { probe: Some(&probe), probe_for: Some((1, (x, y))), ..latest(&built, &mean) };
        s.frame_shown(&shown, || {});
        assert!(s.checking());
        while s.checking() {
            std::thread::sleep(std::time::Duration::from_millis(5));
            s.poll_check();
        }
        assert!(s.result().is_some(), "the probe is on the volume: the check has something to measure");
        s.frame_shown(&shown, || {});
        assert!(!s.checking(), "the same image is not checked again");
    }
}
