//! The Lessons window: the list of lessons in order, and the open lesson's text,
//! formula, "what to try" list and live check result (green when the lesson's
//! point holds, red when not), its figures, and its split-screen button. It only
//! draws: clicking an entry (or "Restart lesson", or the split screen) returns a
//! [`LessonsAction`], and the app loads the scene or makes the comparison.

use super::lessons::{CheckResult, Lesson, LessonPlot, SeriesStyle};
use egui::{Color32, RichText, Ui};

/// The state of the Lessons window, owned by the app.
#[derive(Debug, Default)]
pub struct LessonsState {
    /// The window is shown.
    pub shown: bool,
    /// The index in [`super::lessons::all`] of the open lesson.
    pub current: Option<usize>,
    /// The open lesson's last check result (`None` also when the last check
    /// had nothing to measure).
    pub result: Option<CheckResult>,
    /// What the last check measured (set also when it had nothing to measure,
    /// so that it is not run again on the same image).
    pub checked_for: Option<CheckKey>,
    /// Show every section of the controls panel while a lesson is open (else
    /// only those holding the lesson's controls).
    pub show_all: bool,
    /// The check running on its thread, if one is.
    pub pending: Option<PendingCheck>,
    /// A split-screen comparison waiting for A to render.
    pub ab: Option<AbPending>,
}

/// A split-screen comparison waiting for A's image.
#[derive(Clone, Debug)]
pub struct AbPending {
    /// A's scene: the lesson's scene as edited, with A's overrides.
    pub a: crate::scene::Scene,
}

/// A check running on a thread of its own.
#[derive(Debug)]
pub struct PendingCheck {
    /// What it measures.
    pub key: CheckKey,
    /// The index of the lesson it checks (a result for a lesson closed
    /// meanwhile is dropped).
    pub lesson: usize,
    /// Where its result arrives (`None`: nothing to measure yet).
    pub result: std::sync::mpsc::Receiver<Option<CheckResult>>,
}

/// The sections of the controls panel that a lesson can fold away.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// Coefficients, phase, density, emission (`medium.*`).
    Medium,
    /// The integrators' settings (`render.*` but the display's).
    Integrator,
    /// Light, background and display (`light.*`, `background*`, `display.*`).
    Light,
    /// The camera (`camera.*`).
    Camera,
    /// The convergence plots and the compare mode (`convergence`).
    Convergence,
}

impl Section {
    /// The section that holds the control of scene key `key`.
    pub fn of(key: &str) -> Self {
        if key.starts_with("medium.") {
            Self::Medium
        } else if key.starts_with("light.") || key.starts_with("background") || key.starts_with("display.") {
            Self::Light
        } else if key.starts_with("camera.") {
            Self::Camera
        } else if key == "convergence" {
            Self::Convergence
        } else {
            Self::Integrator
        }
    }
}

/// What a check result was measured on: the job generation, the (generation,
/// pixel) of the probe it read, when it read one, and log2 of the frames for a
/// check that reads the accumulation (`u32::MAX` at the job's last frame; 0 for
/// other checks).
pub type CheckKey = (u64, Option<(u64, (u32, u32))>, u32);

/// What the user asked for in the Lessons window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LessonsAction {
    /// Open (or restart) the lesson of this index.
    pub open: Option<usize>,
    /// Show the open lesson's A/B comparison in split screen.
    pub compare: bool,
    /// Turn the split screen off.
    pub split_off: bool,
}

/// Where the open lesson's split screen stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitState {
    /// Not shown.
    Off,
    /// A is rendering; B follows.
    RenderingA,
    /// A on the left, B on the right.
    On,
}

/// What the Lessons window shows of the open lesson beside its text.
pub struct LessonShown<'a> {
    /// Its last check result.
    pub result: Option<&'a CheckResult>,
    /// A check is running.
    pub checking: bool,
    /// Its figures of the scene on screen.
    pub plots: &'a [LessonPlot],
    /// Its split screen.
    pub split: SplitState,
}

/// Draws the list of `lessons` and the open one (`current`, with what `shown`
/// holds of it); returns what was clicked.
pub fn lessons_ui(ui: &mut Ui, lessons: &[Lesson], current: Option<usize>, shown: &LessonShown<'_>) -> LessonsAction {
    let mut action = LessonsAction::default();
    // Folded while a lesson is open (a new id per lesson: each starts folded).
    egui::CollapsingHeader::new("All lessons").id_salt(("lesson list", current)).default_open(current.is_none()).show(
        ui,
        |ui| {
            for (i, l) in lessons.iter().enumerate() {
                if ui
                    .selectable_label(current == Some(i), l.label())
                    .on_hover_text("Open this lesson: loads its scene")
                    .clicked()
                {
                    action.open = Some(i);
                }
            }
        },
    );
    ui.separator();
    let Some(l) = current.and_then(|i| lessons.get(i)) else {
        ui.label("Choose a lesson: its scene is loaded and the probe pinned where it needs it.");
        return action;
    };
    ui.horizontal(|ui| {
        ui.heading(l.label());
        if ui.button("Restart lesson").on_hover_text("Load the lesson's scene again, undoing your edits").clicked() {
            action.open = current;
        }
    });
    egui::ScrollArea::vertical().max_height(250.0).show(ui, |ui| {
        for paragraph in l.text.split("\n\n") {
            ui.label(paragraph);
        }
        ui.add_space(4.0);
        ui.label(RichText::new(l.formula).monospace().size(14.0));
        ui.add_space(4.0);
        ui.strong("What to try");
        for t in l.what_to_try {
            ui.label(format!("• {t}"));
        }
        for plot in shown.plots {
            lesson_plot_ui(ui, plot);
        }
    });
    if let Some(ab) = &l.compare {
        ui.horizontal(|ui| {
            let tip = format!(
                "Render A ({}) until it settles, store it, then switch to B ({}): the image shows A on the \
                 left half and B on the right",
                ab.a_label, ab.b_label
            );
            if ui.button(format!("Split screen: {} | {}", ab.a_label, ab.b_label)).on_hover_text(tip).clicked() {
                action.compare = true;
            }
            match shown.split {
                SplitState::Off => {}
                SplitState::RenderingA => {
                    ui.label("rendering A...");
                }
                SplitState::On => {
                    if ui.button("Split screen off").clicked() {
                        action.split_off = true;
                    }
                }
            }
        });
    }
    ui.separator();
    ui.horizontal(|ui| {
        ui.strong("Live check");
        if shown.checking {
            ui.weak("checking...");
        }
    });
    match shown.result {
        Some(r) => {
            let (mark, colour) = if r.pass {
                ("passes", Color32::from_rgb(60, 180, 75))
            } else {
                ("fails", Color32::from_rgb(220, 60, 50))
            };
            ui.label(RichText::new(format!("{mark}: {}", r.text)).color(colour));
        }
        None if l.probe_at.is_some() => {
            ui.label("waiting for the render, with the probe pinned on the volume...");
        }
        None => {
            ui.label("waiting for the render...");
        }
    }
    action
}

/// Draws one lesson figure with egui_plot, under its title.
pub fn lesson_plot_ui(ui: &mut Ui, plot: &LessonPlot) {
    use egui_plot::{Legend, Line, Plot, PlotPoints, Points};
    ui.label(RichText::new(&plot.title).strong());
    let mut p = Plot::new(plot.name)
        .height(200.0)
        .legend(Legend::default())
        .x_axis_label(plot.x_label.clone())
        .y_axis_label(plot.y_label.clone())
        .allow_scroll(false);
    if plot.equal_aspect {
        p = p.data_aspect(1.0);
    }
    p.show(ui, |p| {
        for s in &plot.series {
            let points = PlotPoints::from(s.points.clone());
            match s.style {
                SeriesStyle::Line => p.line(Line::new(s.label.clone(), points)),
                SeriesStyle::Points => p.points(Points::new(s.label.clone(), points).radius(3.0)),
            }
        }
    });
}
