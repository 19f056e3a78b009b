//! The charts' colours: one palette for the study, the lessons and the slides.
//!
//! How it works: [`Colour`] is 8-bit sRGB with an opacity (what plotters calls
//! a colour `mix`); the named colours are matplotlib's tab10, which the study
//! and the lesson figures both used before they shared this file, plus black,
//! white, two greys and a navy. [`cycle`] hands them out in order for series
//! that stand for nothing in particular (a lesson plot's curves).

/// An sRGB colour with an opacity from 0 (invisible) to 1 (opaque).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Colour {
    /// Red, 0 to 255.
    pub r: u8,
    /// Green, 0 to 255.
    pub g: u8,
    /// Blue, 0 to 255.
    pub b: u8,
    /// Opacity, 0 to 1.
    pub alpha: f64,
}

impl Colour {
    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b, alpha: 1.0 }
    }

    /// This colour at `opacity` times its own opacity (plotters' `mix`).
    pub const fn mix(self, opacity: f64) -> Self {
        Self { alpha: self.alpha * opacity, ..self }
    }
}

/// tab10 blue.
pub const BLUE: Colour = Colour::rgb(31, 119, 180);
/// tab10 orange.
pub const ORANGE: Colour = Colour::rgb(255, 127, 14);
/// tab10 green.
pub const GREEN: Colour = Colour::rgb(44, 160, 44);
/// tab10 red.
pub const RED: Colour = Colour::rgb(214, 39, 40);
/// tab10 purple.
pub const PURPLE: Colour = Colour::rgb(148, 103, 189);
/// tab10 brown.
pub const BROWN: Colour = Colour::rgb(140, 86, 75);
/// tab10 pink.
pub const PINK: Colour = Colour::rgb(227, 119, 194);
/// tab10 grey.
pub const GREY: Colour = Colour::rgb(127, 127, 127);
/// tab10 olive.
pub const OLIVE: Colour = Colour::rgb(188, 189, 34);
/// tab10 cyan.
pub const CYAN: Colour = Colour::rgb(23, 190, 207);
/// A dark blue beside tab10's (the study's empty-space skipping).
pub const NAVY: Colour = Colour::rgb(40, 40, 110);
/// A darker grey, for keys that stand for no series (a legend's marker shapes).
pub const DARK_GREY: Colour = Colour::rgb(90, 90, 90);
/// Black: axes, text, reference lines.
pub const BLACK: Colour = Colour::rgb(0, 0, 0);
/// White: the background.
pub const WHITE: Colour = Colour::rgb(255, 255, 255);

/// The colours [`cycle`] hands out, in order.
pub const CYCLE: [Colour; 6] = [BLUE, RED, GREEN, ORANGE, PURPLE, BROWN];

/// The colour of the `i`-th series of a chart whose series stand for nothing
/// in particular: [`CYCLE`], round and round.
pub fn cycle(i: usize) -> Colour {
    CYCLE[i % CYCLE.len()]
}
