//! `volscope view --measure N`: the built-in measurement of UI frame time and
//! change-to-image latency. It makes N parameter changes (sigma_s up and down by
//! 5 %), alternately as a drag (preview) and a release (full image), waits for the
//! first image of each (for a release, its first full-resolution image; the
//! preview-size frame a full job shows first is timed too), then holds a drag
//! for two seconds with a change at every UI frame (`measure_drag.rs`), prints
//! the figures and closes the window.

use std::time::{Duration, Instant};

#[path = "measure_drag.rs"]
mod drag;

/// A change whose first image is awaited.
#[derive(Clone, Copy, Debug)]
pub struct PendingChange {
    /// The job generation it made.
    pub generation: u64,
    /// When it was made.
    pub at: Instant,
    /// Sent as a drag (preview).
    pub preview: bool,
    /// A full change's first image (at the preview size) was timed.
    first_timed: bool,
}

impl PendingChange {
    /// A change of `generation` made now, as a drag (`preview`) or a release.
    pub fn new(generation: u64, preview: bool) -> Self {
        Self { generation, at: Instant::now(), preview, first_timed: false }
    }
}

/// The measurement in progress.
#[derive(Debug)]
pub struct Measure {
    changes_left: u32,
    /// The change awaiting its image.
    pub pending: Option<PendingChange>,
    latencies_full_ms: Vec<f64>,
    latencies_preview_ms: Vec<f64>,
    latencies_full_first_ms: Vec<f64>,
    ui_ms: Vec<f64>,
    next_change_at: Instant,
    drag: drag::Drag,
    /// Milliseconds per frame of the last full-resolution image.
    full_frame_ms: f64,
}

/// What the app should do next for the measurement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeasureStep {
    /// Nothing yet.
    Wait,
    /// Make a change, as a drag (`preview`) or a release.
    Change {
        /// Send as a preview.
        preview: bool,
        /// Scale sigma_s up (else down).
        up: bool,
    },
    /// Done: the report was printed; close the window.
    Finished,
}

fn stats(v: &mut [f64]) -> String {
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v.get(((v.len() as f64 - 1.0) * f).round() as usize).copied().unwrap_or(f64::NAN);
    format!("median {:.1} ms, p95 {:.1} ms, max {:.1} ms over {}", q(0.5), q(0.95), q(1.0), v.len())
}

impl Measure {
    /// A measurement of `changes` changes, starting 3 s after the window opens.
    pub fn new(changes: u32) -> Self {
        Self {
            changes_left: changes,
            pending: None,
            latencies_full_ms: Vec::new(),
            latencies_preview_ms: Vec::new(),
            latencies_full_first_ms: Vec::new(),
            ui_ms: Vec::new(),
            next_change_at: Instant::now() + Duration::from_secs(3),
            drag: drag::Drag::default(),
            full_frame_ms: f64::NAN,
        }
    }

    /// Records one UI frame's duration.
    pub fn ui_frame(&mut self, ms: f64) {
        self.ui_ms.push(ms);
    }

    /// A new image of `generation` arrived (a `preview` one, or at full
    /// resolution), its last frame rendered in `frame_ms`. A full change waits
    /// for its first full-resolution image: a full job shows a frame at the
    /// preview size first.
    pub fn image_shown(&mut self, generation: u64, preview: bool, frame_ms: f64) {
        if !preview {
            self.full_frame_ms = frame_ms;
        }
        self.drag.image_shown(generation);
        let Some(p) = &mut self.pending else { return };
        if p.generation != generation {
            return;
        }
        let ms = p.at.elapsed().as_secs_f64() * 1e3;
        if !p.preview && !p.first_timed {
            self.latencies_full_first_ms.push(ms);
            p.first_timed = true;
        }
        if p.preview || !preview {
            if p.preview {
                self.latencies_preview_ms.push(ms)
            } else {
                self.latencies_full_ms.push(ms)
            }
            self.pending = None;
            self.next_change_at = Instant::now() + Duration::from_millis(700);
        }
    }

    /// What to do now; `frames` is the frame count on screen, `size` the full
    /// image size for the report ("512x512").
    pub fn next(&mut self, frames: u32, size: &str) -> MeasureStep {
        if self.pending.is_some() || Instant::now() < self.next_change_at || frames == 0 {
            return MeasureStep::Wait;
        }
        if self.changes_left > 0 {
            self.changes_left -= 1;
            return MeasureStep::Change { preview: self.changes_left % 2 == 1, up: self.changes_left % 4 < 2 };
        }
        // The single changes are done: the held drag, then the report.
        self.drag.start_once();
        if self.drag.holding() {
            return MeasureStep::Change { preview: true, up: self.drag.up() };
        }
        if !self.drag.done() {
            return MeasureStep::Wait;
        }
        println!("ui frame time while rendering: {}", stats(&mut self.ui_ms));
        println!("change to first full-resolution image: {}", stats(&mut self.latencies_full_ms));
        println!("change to first preview image: {}", stats(&mut self.latencies_preview_ms));
        println!("release to its first image (the preview-size frame): {}", stats(&mut self.latencies_full_first_ms));
        println!(
            "{}; change to the first image at least as new: {}",
            self.drag.summary(),
            stats(&mut self.drag.latencies_ms)
        );
        println!("render: {:.1} ms per full-resolution frame at {size}", self.full_frame_ms);
        MeasureStep::Finished
    }

    /// A change was sent as job `generation`, as a drag (`preview`) or a release.
    pub fn changed(&mut self, generation: u64, preview: bool) {
        if self.drag.holding() {
            self.drag.changed(generation);
        } else {
            self.pending = Some(PendingChange::new(generation, preview));
        }
    }

    /// A measured drag holds the pointer down until its preview arrives, and
    /// all through the held drag.
    pub fn holds_pointer(&self) -> bool {
        self.pending.is_some_and(|p| p.preview) || self.drag.holding()
    }
}
