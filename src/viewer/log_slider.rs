//! The logarithmic slider every panel uses for coefficients, scales, counts and
//! lengths that span decades: a rail, a value box to type into, and a label.
//!
//! How it works: [`LogRange`] maps a rail position p in [0, 1] to the value
//! lo * (hi / lo)^p, so equal drags multiply the value by equal ratios; when the
//! reach allows 0 ([`LogRail::zero`]), the rail's left end is exactly 0 (and any
//! value below lo sits there). [`LogRange::fitted`] places the rail's decades
//! around a reference value, the value of the scene as loaded, never the value
//! being dragged, so the rail does not move under the mouse; a value outside the
//! rail (typed, or set by a lesson) widens it by whole decades while nothing is
//! dragged, and a drag keeps the rail it started with.
//!
//! A drag moves the value by the pointer's movement (not to where the pointer
//! is): pressing jumps to the pointer, then each point of movement moves the
//! rail position by one point, or a tenth of one with Shift held, as egui's own
//! `DragValue` does (egui's `Slider` has no fine mode: its handle follows the
//! pointer). Shift pressed before the press adjusts finely from the current
//! value without a jump. The drag's position is kept unrounded in egui's
//! memory and the value shown is the roundest number within half a point of it
//! (egui's smart aim), so a slow fine drag is never rounded back to where it
//! was. The box beside the rail is an egui `DragValue` (type a value, Enter
//! sets it exactly, within [`LogRail::typed`]); a value beyond the rail is kept
//! until the rail is dragged. For screen readers (and tests) the rail is an
//! accessibility slider that takes a set value, increment and decrement.

use crate::limits::panel::LogRail;
use egui::accesskit::{Action, ActionData};
use egui::emath::{Numeric, smart_aim};
use egui::{DragValue, Response, Sense, Ui, WidgetInfo, vec2};

/// How much slower the rail moves with Shift held (egui's `DragValue` uses the
/// same factor for its own fine drag).
pub const FINE_FACTOR: f64 = 0.1;

/// The reference to pass for a rail shown whole ([`LogRail::decades`] infinite),
/// which no loaded value places.
pub const NO_REFERENCE: f64 = f64::NAN;

/// A logarithmic rail: the value at each position along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRange {
    lo: f64,
    hi: f64,
    zero: bool,
}

impl LogRange {
    /// [`LogRail::decades`] of `rail`'s reach around `reference` (the loaded
    /// scene's value): from one decade below the decade that holds it, so the
    /// reference lies in the middle third of a three-decade rail, shifted to
    /// stay inside the reach. A reference that is not a positive number (a
    /// quantity loaded as 0) takes the reach's geometric middle.
    pub fn fitted(rail: &LogRail, reference: f64) -> Self {
        let (log_min, log_max) = (rail.min_positive.log10(), rail.max.log10());
        let window = rail.decades.min(log_max - log_min);
        let log_ref =
            if reference > 0.0 && reference.is_finite() { reference.log10() } else { 0.5 * (log_min + log_max) };
        // max then min, not clamp: with the whole reach shown, log_max - window
        // may round an ulp below log_min, where clamp would panic.
        let start = (log_ref - 0.5 * (window - 1.0)).floor().max(log_min).min(log_max - window);
        // The reach's own ends where the window touches them, so no powf
        // round-off there; log10's own round-off is ~1e-16 decade, and 1e-9
        // decade (a ratio of 1 + 2.3e-9) is far below one pixel of rail.
        const TOUCH_DECADES: f64 = 1e-9;
        let lo = if start <= log_min + TOUCH_DECADES { rail.min_positive } else { 10f64.powf(start) };
        let hi = if start + window >= log_max - TOUCH_DECADES { rail.max } else { 10f64.powf(start + window) };
        Self { lo, hi, zero: rail.zero }
    }

    /// The rail's largest value.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// This rail widened by whole decades to hold `value`, inside `rail`'s
    /// reach (0 and values below the reach change nothing: they sit at the
    /// left end).
    pub fn including(self, value: f64, rail: &LogRail) -> Self {
        let mut r = self;
        if value > r.hi {
            r.hi = 10f64.powf(value.log10().ceil()).min(rail.max).max(r.hi);
        } else if value > 0.0 && value < r.lo {
            r.lo = 10f64.powf(value.log10().floor()).max(rail.min_positive).min(r.lo);
        }
        r
    }

    /// The position in [0, 1] of `value`: 0 at lo and below (0 included), 1 at
    /// hi and above.
    pub fn position_of(&self, value: f64) -> f64 {
        if value.is_nan() || value <= self.lo || self.hi <= self.lo {
            0.0
        } else if value >= self.hi {
            1.0
        } else {
            (value / self.lo).ln() / (self.hi / self.lo).ln()
        }
    }

    /// The value at `position` (clamped to [0, 1]): 0 at the left end when the
    /// reach allows it, else lo * (hi / lo)^position.
    pub fn value_at(&self, position: f64) -> f64 {
        if position <= 0.0 && self.zero { 0.0 } else { self.lo * (self.hi / self.lo).powf(position.clamp(0.0, 1.0)) }
    }

    /// The roundest value within `radius` (in rail position) of `position`.
    fn aimed(&self, position: f64, radius: f64) -> f64 {
        smart_aim::best_in_range_f64(self.value_at(position - radius), self.value_at(position + radius))
    }

    /// How fast the value box should move per point at `value`, for a rail of
    /// `travel_px` points: the rail's own rate there (d value / d position is
    /// value * ln(hi / lo)), at lo for values below it, so 0 can be dragged up.
    fn speed_at(&self, value: f64, travel_px: f64) -> f64 {
        value.max(self.lo) * (self.hi / self.lo).ln() / travel_px
    }
}

/// A drag in progress: its unrounded rail position and the rail it started on.
#[derive(Clone, Copy, Debug)]
struct DragState {
    position: f64,
    range: LogRange,
}

/// `v` as `N`, rounded to a whole number for an integer type (egui's
/// `from_f64` truncates).
fn to_numeric<N: Numeric>(v: f64) -> N {
    N::from_f64(if N::INTEGRAL { v.round() } else { v })
}

/// The rail's travel: its width less a handle radius at either end, as egui's
/// slider insets it, so that a handle at either end stays inside.
fn travel(rect: egui::Rect) -> egui::Rangef {
    rect.x_range().shrink(handle_radius(rect))
}

/// The handle's radius for a rail of this height (egui's slider proportion).
fn handle_radius(rect: egui::Rect) -> f32 {
    rect.height() / 2.5
}

/// A logarithmic slider for `value`: the rail (its decades fitted around
/// `reference`, the loaded scene's value; see [`LogRange::fitted`]), a value box
/// to type into and `label`, with `tip` and how to drag as the tooltip.
/// Returns the union of the three responses, changed when the value changed.
pub fn log_slider_ui<N: Numeric>(
    ui: &mut Ui,
    value: &mut N,
    label: &str,
    rail: &LogRail,
    reference: f64,
    tip: &str,
) -> Response {
    let tip = format!("{tip}\n\nDrag the rail (hold Shift for 10x finer), or click the number and type a value");
    ui.horizontal(|ui| {
        let size = vec2(ui.spacing().slider_width, ui.spacing().interact_size.y);
        let (rect, mut rail_response) = ui.allocate_exact_size(size, Sense::drag());
        let fitted = LogRange::fitted(rail, reference);
        let before = value.to_f64();
        let range = drag_rail(ui, &rail_response, value, fitted.including(before, rail), rail);
        if value.to_f64() != before {
            rail_response.mark_changed();
        }
        paint_rail(ui, &rail_response, range.position_of(value.to_f64()));
        let v = value.to_f64();
        rail_response.widget_info(|| WidgetInfo::slider(ui.is_enabled(), v, label));
        ui.ctx().accesskit_node_builder(rail_response.id, |node| {
            node.set_min_numeric_value(range.value_at(0.0));
            node.set_max_numeric_value(range.hi());
            for action in [Action::SetValue, Action::Increment, Action::Decrement] {
                node.add_action(action);
            }
        });
        let speed = range.speed_at(value.to_f64(), f64::from(travel(rect).span()));
        let typed = rail.typed();
        let number = ui.add(
            DragValue::new(value)
                .speed(speed)
                .range(to_numeric::<N>(*typed.start())..=to_numeric::<N>(*typed.end()))
                // A value beyond the rail (typed elsewhere) stays until dragged.
                .clamp_existing_to_range(false),
        );
        let name = ui.label(label);
        rail_response = rail_response.labelled_by(name.id);
        let number = number.labelled_by(name.id);
        (rail_response | number | name).on_hover_text(tip)
    })
    .inner
}

/// Moves `value` by this frame's drag, accessibility request or step on the
/// rail `range`; returns the rail in use (the drag's own while one lasts).
fn drag_rail<N: Numeric>(ui: &Ui, response: &Response, value: &mut N, range: LogRange, rail: &LogRail) -> LogRange {
    let id = response.id;
    let travel = travel(response.rect);
    let travel_px = f64::from(travel.span().max(1.0));
    let fine = ui.input(|i| i.modifiers.shift_only());
    let factor = if fine { FINE_FACTOR } else { 1.0 };
    let mut range = range;
    if response.drag_started() {
        // A press jumps to the pointer, unless Shift asks to adjust from here.
        let position = match response.interact_pointer_pos() {
            Some(p) if !fine => f64::from((p.x - travel.min) / travel.span().max(1.0)),
            _ => range.position_of(value.to_f64()),
        };
        ui.data_mut(|d| d.insert_temp(id, DragState { position: position.clamp(0.0, 1.0), range }));
    } else if response.dragged()
        && let Some(mut s) = ui.data(|d| d.get_temp::<DragState>(id))
    {
        // Clamped, so that turning back past an end moves the value at once.
        s.position = (s.position + f64::from(response.drag_delta().x) * factor / travel_px).clamp(0.0, 1.0);
        ui.data_mut(|d| d.insert_temp(id, s));
    }
    if let Some(s) = ui.data(|d| d.get_temp::<DragState>(id)).filter(|_| response.dragged()) {
        range = s.range;
        // Half a point of (fine) drag either side: the value's shown precision.
        *value = to_numeric(range.aimed(s.position, 0.5 * factor / travel_px));
    } else {
        ui.data_mut(|d| d.remove::<DragState>(id));
    }
    let typed = rail.typed();
    let request = ui.input(|i| {
        let set = i.accesskit_action_requests(id, Action::SetValue).find_map(|r| match r.data {
            Some(ActionData::NumericValue(v)) => Some(v),
            _ => None,
        });
        let steps = i.num_accesskit_action_requests(id, Action::Increment) as f64
            - i.num_accesskit_action_requests(id, Action::Decrement) as f64;
        (set, steps)
    });
    match request {
        (Some(v), _) => *value = to_numeric(v.clamp(*typed.start(), *typed.end())),
        // One point of rail per step.
        (None, steps) if steps != 0.0 => {
            let position = range.position_of(value.to_f64()) + steps / travel_px;
            *value = to_numeric(range.aimed(position, 0.5 / travel_px));
        }
        _ => {}
    }
    range
}

/// Paints the rail and its handle at `position` (in [0, 1]).
fn paint_rail(ui: &Ui, response: &Response, position: f64) {
    let rect = response.rect;
    if !ui.is_rect_visible(rect) {
        return;
    }
    let visuals = &ui.visuals().widgets;
    let half_height = 0.5 * ui.spacing().slider_rail_height;
    let rail = egui::Rect::from_center_size(rect.center(), vec2(rect.width(), 2.0 * half_height));
    ui.painter().rect_filled(rail, visuals.inactive.corner_radius, visuals.inactive.bg_fill);
    let x = egui::lerp(travel(rect), position as f32);
    let handle = ui.style().interact(response);
    ui.painter().circle(
        egui::pos2(x, rect.center().y),
        handle_radius(rect) + handle.expansion,
        handle.bg_fill,
        handle.fg_stroke,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    const REACH: LogRail = LogRail { min_positive: 1e-4, max: 1e4, zero: true, decades: 3.0 };

    /// Whether `a` and `b` agree to 1e-12 relative.
    fn close(a: f64, b: f64) -> bool {
        (a / b - 1.0).abs() < 1e-12
    }

    #[test]
    fn positions_round_trip_through_values() {
        let r = LogRange::fitted(&REACH, 4.0);
        for v in [0.1001, 0.37, 1.0, 4.0, 17.3, 99.0, 100.0] {
            let back = r.value_at(r.position_of(v));
            assert!((back / v - 1.0).abs() < 1e-12, "{v} came back as {back}");
        }
        for p in [0.01, 0.25, 0.5, 0.9, 1.0] {
            let back = r.position_of(r.value_at(p));
            assert!((back - p).abs() < 1e-12, "position {p} came back as {back}");
        }
    }

    #[test]
    fn equal_drags_multiply_by_equal_ratios() {
        let r = LogRange::fitted(&REACH, 4.0);
        // Tenths of the rail from 0.1 (the left end itself is 0, below).
        let ratios: Vec<f64> =
            (2..=10).map(|i| r.value_at(f64::from(i) / 10.0) / r.value_at(f64::from(i - 1) / 10.0)).collect();
        // Three decades over the rail: a tenth of it is 10^0.3.
        for q in &ratios {
            assert!((q / 10f64.powf(0.3) - 1.0).abs() < 1e-12, "ratios per tenth of the rail: {ratios:?}");
        }
        // A reach with 0 has it at the left end; one without has lo there.
        assert_eq!(r.value_at(0.0), 0.0);
        assert_eq!(LogRange::fitted(&LogRail { zero: false, ..REACH }, 4.0).value_at(0.0), 0.1);
    }

    #[test]
    fn the_rail_fits_the_loaded_value() {
        // ms_cloud's sigma_a 0.01 and sigma_s 4, dense_cloud's irradiance 26, a
        // threshold of 0.001: three decades, the value in their middle third.
        for v in [0.01, 0.5, 4.0, 26.0, 1e-3, 9.99, 10.0] {
            let r = LogRange::fitted(&REACH, v);
            assert!((r.hi / r.lo / 1000.0 - 1.0).abs() < 1e-9, "{v}: {r:?} is not three decades");
            let p = r.position_of(v);
            assert!((1.0 / 3.0 - 1e-9..=2.0 / 3.0 + 1e-9).contains(&p), "{v} sits at {p} of {r:?}");
        }
        // At the reach's ends the window shifts inside it.
        let top = LogRange::fitted(&REACH, 5e3);
        assert!(close(top.lo, 10.0) && top.hi == 1e4, "{top:?}");
        let bottom = LogRange::fitted(&REACH, 2e-4);
        assert!(bottom.lo == 1e-4 && close(bottom.hi, 0.1), "{bottom:?}");
        // A reach narrower than the window is shown whole, whatever the reference.
        let steps = LogRail { min_positive: 1.0, max: 4096.0, zero: false, decades: f64::INFINITY };
        assert_eq!(LogRange::fitted(&steps, 64.0), LogRange { lo: 1.0, hi: 4096.0, zero: false });
        // A quantity loaded as 0 gets the reach's middle.
        assert_eq!(LogRange::fitted(&REACH, 0.0), LogRange::fitted(&REACH, 1.0));
    }

    #[test]
    fn a_value_beyond_the_rail_widens_it_by_decades() {
        let r = LogRange::fitted(&REACH, 4.0);
        let wide = r.including(3e3, &REACH);
        assert_eq!((wide.lo, wide.hi), (r.lo, 1e4));
        let low = r.including(0.02, &REACH);
        assert!(close(low.lo, 0.01) && low.hi == r.hi, "{low:?}");
        assert_eq!(r.including(0.0, &REACH), r, "0 sits at the left end");
        assert_eq!(r.including(5e6, &REACH).hi, 1e4, "never past the reach");
    }

    #[test]
    fn the_aimed_value_is_round_and_near() {
        let r = LogRange::fitted(&REACH, 4.0);
        let p = r.position_of(3.3337);
        let v = r.aimed(p, 0.5 / 84.0);
        assert!((v / 3.3337 - 1.0).abs() < 0.05, "{v}");
        assert!(format!("{v}").len() <= 4, "a round number: {v}");
        // Integer controls round to whole numbers.
        assert_eq!(to_numeric::<u32>(63.6), 64);
    }
}
