//! The single-scattering ray marcher: the volume rendering equation with one
//! bounce toward a directional light, estimated along the camera ray between its
//! entry and exit points t0 and t1.
//!
//! How it works: [t0, t1] is cut into n equal subsegments; each gets one sample
//! (its middle, or a uniform point with jitter). At a sample x with density d:
//! sigma_t = d * (sigma_a + sigma_s), the subsegment's attenuation is
//! `att = exp(-sigma_t dx)` and its source is
//! `S = d sigma_s * phase * E * T_light(x) + d sigma_a * Le`. The subsegment adds
//! `T_before * w * S` where the weight w is
//! - Riemann (the lesson's sum): `att * dx`, i.e. the source times dx times the
//!   transmittance to the subsegment's far end;
//! - energy-conserving: `(1 - att) / sigma_t`, the exact integral of
//!   `exp(-sigma_t s)` over the subsegment (see [`quadrature`]).
//!
//! Forward marching carries T from t0; backward marching composites from t1 as
//! `L = L * att + w S`, which is the same sum in the other order (so the same image
//! for the same samples, up to rounding). Termination (forward only): below the
//! threshold a cut-off stops and treats the rest as opaque (biased: dark by what
//! lies behind), roulette survives with probability 1/d and multiplies T by d
//! (unbiased).
//!
//! What a scene needs is decided once, by [`KernelFeatures::for_scene`]: the CPU
//! dispatches on it to a loop monomorphised for the density field, the light
//! strategy and whether the medium scatters or emits ([`dispatch`]); the GPU turns
//! the same value into pipeline constants (`gpu::pipeline_constants`).
//!
//! The pieces, each in its own file: [`quadrature`] (weights and attenuation),
//! [`light`] (transmittance toward the light: closed form, marched, baked),
//! [`march`] (the loop over subsegments), [`dispatch`] (scene to kernel) and
//! [`features`] (the specialisation). Peers such as a path-tracing integrator go
//! beside these files, not inside them.
//!
//! Names are the same in Rust and in `shaders/render.wgsl`, in the same order:
//!
//! | Rust | WGSL |
//! |---|---|
//! | [`march::Marcher`] (coefficients, settings) | `scene: SceneParams` and the override constants |
//! | [`march::MarchInputs`] (what every subsegment of one ray shares) | `MarchInputs` |
//! | [`march::Marcher::subsegment`] | `subsegment()` |
//! | [`march::Subsegment`] | `Subsegment` (the WGSL struct keeps attenuation and weighted source; the probe's extra fields are CPU-only) |
//! | [`quadrature::Factors`], [`quadrature::factors`] | `Factors`, `factors()` |
//! | [`march::MarchState`], `forward_step`, `backward_step` | `MarchState`, `forward_step()`, `backward_step()` |
//! | [`quadrature::attenuation`] | `attenuation()` |
//! | [`quadrature::energy_conserving_weight`] | `energy_conserving_weight()` |
//! | [`light::LightTransmittance::transmittance`] | `light_transmittance()` |
//! | [`crate::density::optical_depth`] | the `LIGHT_KIND == 1` loop of `light_transmittance()` |
//! | [`dispatch::trace`] | `trace()` |

pub mod dispatch;
pub mod features;
pub mod light;
pub mod march;
pub mod quadrature;
pub mod skip;
pub mod tracking;
pub mod volpath;

pub use dispatch::{trace, trace_observed};
pub use features::{DensityKind, KernelFeatures, KernelPath, LightKind};
pub use march::{MarchObserver, Subsegment};
