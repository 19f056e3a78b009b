//! Contributions by scattering order: what volpath reports, beside the radiance
//! it returns, to whoever accumulates the image order by order
//! ([`crate::order_accumulator::OrderAccumulator`]).
//!
//! How it works: [`super::volpath::Volpath::trace`] calls [`OrderSink::add`]
//! beside every `radiance +=` with the contribution's order (the number of real
//! scattering events before it) and its [`Contribution`] kind. A light
//! contribution (next-event estimate, background, environment) at order k
//! carries albedo^k per channel in the throughput; an emission contribution is
//! reported with the (1 - albedo) factor of sigma_a = sigma_t (1 - albedo) left
//! out (beta * sigma_t Le / sigma_bar, albedo^k again in beta), so that a render
//! at albedo 1, which emits nothing, still holds what any albedo a' < 1 would
//! emit. `()` is the sink of the plain render: [`OrderSink::ACTIVE`] is false,
//! the calls sit behind `if S::ACTIVE`, and monomorphisation removes them with
//! the arithmetic that feeds them (the pattern of
//! [`super::tracking::TrackObserver`]).
//!
//! The GPU's sink is `order_add()` in `shaders/integrator/orders.wgsl`, behind
//! the pipeline constant `ORDERS` (see [`crate::gpu::GpuRenderer::set_orders`]).

use glam::Vec3;

/// What a contribution is, for its reweighting by albedo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contribution {
    /// Light that reached the path from outside the medium: next-event estimates
    /// of the directional light, the background and the environment. At order k
    /// it scales with albedo^k.
    Light,
    /// Emission with its (1 - albedo) factor left out: at order k the image gets
    /// albedo^k (1 - albedo) times the value reported as albedo^k.
    Emission,
}

/// Receives volpath's contributions with their scattering order; `()` receives
/// nothing and costs nothing.
pub trait OrderSink {
    /// False for a sink that ignores everything: the integrator then skips the
    /// calls and what it would compute for them.
    const ACTIVE: bool = true;
    /// One contribution `value` (RGB radiance, already weighted by the path's
    /// throughput) at scattering order `order`.
    fn add(&mut self, order: u32, kind: Contribution, value: Vec3);
}

impl OrderSink for () {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn add(&mut self, _order: u32, _kind: Contribution, _value: Vec3) {}
}
