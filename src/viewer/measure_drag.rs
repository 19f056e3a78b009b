//! The held-drag phase of `volscope view --measure N`: after the N single
//! changes, sigma_s changes at every UI frame for [`DRAG_SECS`] seconds with the
//! pointer held, as a slider dragged by hand does, and each change is timed to
//! the first image on screen that is at least as new (an image of a later
//! position answers every earlier one: the image follows the mouse). A child
//! module of `measure`.

use std::time::{Duration, Instant};

/// How long the drag lasts, seconds.
pub const DRAG_SECS: u64 = 2;
/// After the drag, how long its last changes may wait for an image, seconds.
const SETTLE_SECS: u64 = 5;

/// The drag: its changes waiting for an image, and what was measured.
#[derive(Debug, Default)]
pub struct Drag {
    until: Option<Instant>,
    /// Changes (generation, when) not answered by an image yet.
    waiting: Vec<(u64, Instant)>,
    changes: u32,
    images: u32,
    /// Milliseconds from each change to the first image at least as new.
    pub latencies_ms: Vec<f64>,
}

impl Drag {
    /// Starts the drag now, unless it was started.
    pub fn start_once(&mut self) {
        if self.until.is_none() {
            self.until = Some(Instant::now() + Duration::from_secs(DRAG_SECS));
        }
    }

    /// The direction of the next change: ten up (5 % each), then ten down.
    pub fn up(&self) -> bool {
        self.changes % 20 < 10
    }

    /// True while the pointer is held: from the start to [`DRAG_SECS`] later.
    pub fn holding(&self) -> bool {
        self.until.is_some_and(|t| Instant::now() < t)
    }

    /// True once the drag is over and its changes are answered (or waited for
    /// long enough).
    pub fn done(&self) -> bool {
        self.until.is_some_and(|t| {
            let now = Instant::now();
            now >= t && (self.waiting.is_empty() || now >= t + Duration::from_secs(SETTLE_SECS))
        })
    }

    /// A change of `generation` was sent.
    pub fn changed(&mut self, generation: u64) {
        self.changes += 1;
        self.waiting.push((generation, Instant::now()));
    }

    /// An image of `generation` arrived: it answers every change up to it.
    pub fn image_shown(&mut self, generation: u64) {
        if self.until.is_none() {
            return;
        }
        let before = self.waiting.len();
        let now = Instant::now();
        self.waiting.retain(|(g, at)| {
            let answered = *g <= generation;
            if answered {
                self.latencies_ms.push((now - *at).as_secs_f64() * 1e3);
            }
            !answered
        });
        if self.waiting.len() < before {
            self.images += 1;
        }
    }

    /// The report's line head: changes, images, unanswered changes.
    pub fn summary(&self) -> String {
        format!(
            "held drag ({DRAG_SECS} s, a change every UI frame): {} changes, {} new images, {} changes never \
             answered",
            self.changes,
            self.images,
            self.waiting.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_answers_every_change_up_to_its_generation() {
        let mut d = Drag::default();
        d.image_shown(1);
        assert!(d.latencies_ms.is_empty(), "nothing is timed before the drag starts");
        d.start_once();
        assert!(d.holding() && !d.done());
        for g in 3..=6 {
            d.changed(g);
        }
        d.image_shown(2);
        assert!(d.latencies_ms.is_empty(), "an older image answers nothing");
        d.image_shown(4);
        assert_eq!(d.latencies_ms.len(), 2, "3 and 4 answered by the image of 4");
        d.image_shown(6);
        assert_eq!(d.latencies_ms.len(), 4);
        assert!(d.summary().contains("4 changes, 2 new images, 0 changes never answered"), "{}", d.summary());
        assert!(d.up(), "ten changes up first");
    }
}
