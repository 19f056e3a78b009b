//! The choices a scene's `[render]` and `[display]` tables make by name: the
//! marching direction, the quadrature, termination, the integrator, volpath's
//! transmittance estimator and free flights, and the tone map. Each is a
//! snake_case string in a scene file (serde), refused by name when unknown.
//!
//! How it works: plain enums with their scene-file names; what each choice
//! does is in the integrators' module docs, where the names are used.

use serde::{Deserialize, Serialize};

/// Marching direction along the camera ray.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum March {
    /// From t0 (nearest the eye) to t1, carrying the transmittance.
    #[default]
    Forward,
    /// From t1 back to t0, compositing over what lies behind; cannot terminate early.
    Backward,
}

/// How each subsegment's in-scattered (and emitted) radiance is integrated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quadrature {
    /// The lesson's sum: source * dx * transmittance to the subsegment's far end.
    Riemann,
    /// Source * (1 - exp(-sigma_t dx)) / sigma_t: exact for a source constant over the
    /// subsegment, so a dense subsegment never returns more than its source.
    #[default]
    EnergyConserving,
}

/// What happens to a forward-marched ray once its transmittance is small.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// March to t1 always.
    #[default]
    None,
    /// Stop below `roulette_threshold`: fast and biased (dark by what is left behind).
    Cutoff,
    /// Below `roulette_threshold`, survive with probability 1/d and multiply the
    /// transmittance by d: unbiased.
    Roulette,
}

/// Which estimator of the volume rendering equation renders the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// The lesson's ray marcher: deterministic steps, single scattering (the default).
    #[default]
    RayMarch,
    /// Unbiased null-scattering path tracing: delta tracking against a majorant
    /// grid, next-event estimation, multiple scattering.
    Volpath,
}

/// How volpath estimates transmittance along shadow rays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransmittanceEstimator {
    /// Ratio tracking: the product of null-collision probabilities (the default).
    #[default]
    Ratio,
    /// Delta tracking: 1 if the shadow ray gets through, 0 at its first real collision.
    Delta,
    /// Residual ratio tracking: closed form over a control (the cell's minimum
    /// density), ratio tracking of the rest.
    ResidualRatio,
}

/// How volpath samples the free flights of its path segments (heterogeneous
/// media; see `integrator::decomposition`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FreeFlight {
    /// Delta tracking against the majorant: a density lookup at every tentative
    /// collision (the default).
    #[default]
    Delta,
    /// Decomposition tracking: the minorant's homogeneous part of the density
    /// collides with no lookup, only the residual above it is looked up.
    Decomposition,
}

/// How PNG output maps radiance (after exposure) into [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tonemap {
    /// Clamp to [0, 1] (the conventions' default).
    #[default]
    Clamp,
    /// x / (1 + x), per channel.
    Reinhard,
}
