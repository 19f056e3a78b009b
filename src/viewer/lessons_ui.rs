//! The Lessons panel, docked right of the image: the list of lessons in order,
//! and the open lesson's text, formula, "what to try" list and figures, with
//! its split-screen button and progress and its live check result (green when
//! the lesson's point holds, red when not) kept in view at the panel's foot;
//! and the "Lessons" switch that shows and hides it.
//!
//! How it works: it only draws. [`lessons_ui`] reads the session
//! ([`LessonSession`]: the open lesson, its check result, whether a check
//! runs) and returns what was clicked as a [`LessonsAction`] (open or restart a
//! lesson, start or end the split screen), which the app forwards to the
//! session. The foot is laid out before anything else, so that nothing above
//! it (the list of lessons expanded, a long text) can push it out of the
//! window; everything else scrolls, and every text wraps at the panel's width,
//! the monospace formula included. [`LessonsView`] is the panel's own state
//! (shown, whether the controls panel shows every section during a lesson, and
//! where the panel was drawn); [`Section`] says which section of the controls
//! panel holds a lesson's control.

use super::split_overlay_ui::{SplitView, split_progress_text};
use crate::lessons::{LessonPlot, LessonSession, SplitState};
use crate::plot::Style;
use egui::{Color32, RichText, Ui};

/// The Lessons panel's own state, owned by the app.
#[derive(Clone, Copy, Debug, Default)]
pub struct LessonsView {
    /// The panel is shown.
    pub shown: bool,
    /// Show every section of the controls panel while a lesson is open (else
    /// only those holding the lesson's controls).
    pub show_all: bool,
    /// Where the panel was drawn in the last frame (`None` while hidden).
    pub panel_rect: Option<egui::Rect>,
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

/// What the user asked for in the Lessons panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LessonsAction {
    /// Open (or restart) the lesson of this index.
    pub open: Option<usize>,
    /// Show the open lesson's A/B comparison in split screen.
    pub compare: bool,
    /// Turn the split screen off.
    pub split_off: bool,
    /// Hide the panel.
    pub hide: bool,
}

/// The "Lessons" switch that shows the panel (floating at the window's top
/// right while the panel is hidden) and hides it (in the panel's header);
/// returns whether it was clicked.
pub fn lessons_toggle_ui(ui: &mut Ui, shown: bool) -> bool {
    ui.selectable_label(shown, "Lessons")
        .on_hover_text("Guided lessons: each loads a scene and checks its point on the live render")
        .clicked()
}

/// Draws the list of lessons and the open one of `session`, with `plots` (its
/// figures of the scene on screen) and where its split screen stands; returns
/// what was clicked.
pub fn lessons_ui(ui: &mut Ui, session: &LessonSession, split: &SplitView, plots: &[LessonPlot]) -> LessonsAction {
    let mut action = LessonsAction::default();
    let current = session.index();
    ui.horizontal(|ui| {
        ui.strong("Guided lessons");
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            action.hide = lessons_toggle_ui(ui, true);
        });
    });
    let lesson = session.lesson();
    // The split screen and the check stay in view at the foot: laid out first,
    // they keep their room whatever the list and the text above need.
    if let Some(l) = lesson {
        egui::Panel::bottom("lesson check").show(ui, |ui| {
            if let Some(ab) = &l.compare {
                split_ui(ui, ab, split, &mut action);
            }
            check_ui(ui, session, l.probe_at.is_some());
        });
    }
    egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
        lesson_list_ui(ui, current, &mut action);
        ui.separator();
        match lesson {
            Some(l) => lesson_text_ui(ui, l, plots, &mut action.open, current),
            None => {
                ui.label("Choose a lesson: its scene is loaded and the probe pinned where it needs it.");
            }
        }
    });
    action
}

/// The list of every lesson, folded while one is open (a new id per lesson:
/// each starts folded); a click asks for that lesson.
fn lesson_list_ui(ui: &mut Ui, current: Option<usize>, action: &mut LessonsAction) {
    let header = egui::CollapsingHeader::new("All lessons").id_salt(("lesson list", current));
    header.default_open(current.is_none()).show(ui, |ui| {
        for (i, l) in crate::lessons::all().iter().enumerate() {
            let entry = ui.selectable_label(current == Some(i), l.label());
            if entry.on_hover_text("Open this lesson: loads its scene").clicked() {
                action.open = Some(i);
            }
        }
    });
}

/// The open lesson `l` (index `current`): its title and restart button (a
/// click sets `open`), text, formula, "what to try" list and `plots`, every
/// line wrapped at the panel's width.
fn lesson_text_ui(
    ui: &mut Ui,
    l: &crate::lessons::Lesson,
    plots: &[LessonPlot],
    open: &mut Option<usize>,
    current: Option<usize>,
) {
    ui.horizontal_wrapped(|ui| {
        ui.heading(l.label());
        if ui.button("Restart lesson").on_hover_text("Load the lesson's scene again, undoing your edits").clicked() {
            *open = current;
        }
    });
    for paragraph in l.text.split("\n\n") {
        ui.label(paragraph);
    }
    ui.add_space(4.0);
    // A formula line is often wider than the panel: wrapped, a long line goes
    // on under itself rather than past the panel's edge.
    egui::Frame::group(ui.style()).show(ui, |ui| {
        ui.add(egui::Label::new(RichText::new(l.formula).monospace().size(14.0)).wrap());
    });
    ui.add_space(4.0);
    ui.strong("What to try");
    for t in l.what_to_try {
        ui.add(egui::Label::new(format!("• {t}")).wrap());
    }
    for plot in plots {
        lesson_plot_ui(ui, plot);
    }
}

/// The split screen's button, its off button once it shows, and its progress.
fn split_ui(ui: &mut Ui, ab: &crate::lessons::AbCompare, split: &SplitView, action: &mut LessonsAction) {
    ui.horizontal_wrapped(|ui| {
        let tip = format!(
            "Render A ({}) until it settles, store it, then switch to B ({}): the image shows A on the \
             left half and B on the right",
            ab.a_label, ab.b_label
        );
        if ui.button(format!("Split screen: {} | {}", ab.a_label, ab.b_label)).on_hover_text(tip).clicked() {
            action.compare = true;
        }
        if let SplitState::On { .. } = split.state
            && ui.button("Split screen off").clicked()
        {
            action.split_off = true;
        }
    });
    if let Some(progress) = split_progress_text(split) {
        ui.label(progress);
    }
    ui.separator();
}

/// The live check: its last result, or what it waits for.
fn check_ui(ui: &mut Ui, session: &LessonSession, probe_pinned: bool) {
    ui.horizontal(|ui| {
        ui.strong("Live check");
        if session.checking() {
            ui.weak("checking...");
        }
    });
    match session.result() {
        Some(r) => {
            let (mark, colour) = if r.pass {
                ("passes", Color32::from_rgb(60, 180, 75))
            } else {
                ("fails", Color32::from_rgb(220, 60, 50))
            };
            ui.label(RichText::new(format!("{mark}: {}", r.text)).color(colour));
        }
        None if probe_pinned => {
            ui.label("waiting for the render, with the probe pinned on the volume...");
        }
        None => {
            ui.label("waiting for the render...");
        }
    }
}

/// Draws one lesson figure with egui_plot, under its title: the chart's series
/// as lines, or as points where they are markers.
pub fn lesson_plot_ui(ui: &mut Ui, plot: &LessonPlot) {
    use egui_plot::{Legend, Line, Plot, PlotPoints, Points};
    let chart = &plot.chart;
    ui.label(RichText::new(&chart.title).strong());
    let mut p = Plot::new(plot.name)
        .height(200.0)
        .legend(Legend::default())
        .x_axis_label(chart.x.label.clone())
        .y_axis_label(chart.y.label.clone())
        .allow_scroll(false);
    if chart.equal_aspect {
        p = p.data_aspect(1.0);
    }
    p.show(ui, |p| {
        for s in &chart.series {
            let points = PlotPoints::from(s.points.clone());
            match s.style {
                Style::Markers(_) => p.points(Points::new(s.label.clone(), points).radius(3.0)),
                _ => p.line(Line::new(s.label.clone(), points)),
            }
        }
    });
}
