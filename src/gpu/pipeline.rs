//! The GPU side of the one specialisation decision: a [`KernelFeatures`] (decided
//! in the core, `integrator::features`) as the pipeline-overridable constants of
//! `shaders/integrator/features.wgsl`.

#[cfg(any(test, feature = "test-support"))]
use crate::emission::EmissionKind;
use crate::gpu::wgsl_code::WgslCode;
use crate::integrator::KernelFeatures;
#[cfg(any(test, feature = "test-support"))]
use crate::integrator::{
    DensityKind, IntegratorFeatures, LightKind, RayMarchFeatures, SharedFeatures, VolpathFeatures,
};
use crate::scene::IntegratorKind;
#[cfg(any(test, feature = "test-support"))]
use crate::scene::SamplerKind;
#[cfg(any(test, feature = "test-support"))]
use crate::scene::{FreeFlight, Termination, TransmittanceEstimator};

/// The values of the overridable constants in shaders/integrator/features.wgsl
/// and `SAMPLER` in shaders/rng.wgsl (keep the names in sync with their
/// `override` declarations; the naga test builds every value).
pub fn pipeline_constants(f: &KernelFeatures) -> Vec<(&'static str, f64)> {
    let b = |v: bool| if v { 1.0 } else { 0.0 };
    let (sh, r, v) = (&f.shared, f.ray_march(), f.volpath());
    vec![
        ("SHAPE_BOX", b(sh.shape_box)),
        constant(sh.density),
        constant(r.light),
        ("SCATTER", b(sh.scatter)),
        ("EMIT", b(sh.emit)),
        constant(sh.emission),
        ("HG", b(sh.hg)),
        constant(r.termination),
        ("BACKWARD", b(r.backward)),
        ("ENERGY_CONSERVING", b(r.energy_conserving)),
        ("JITTER", b(r.jitter)),
        ("PIXEL_JITTER", b(sh.pixel_jitter)),
        ("VOLPATH", b(f.integrator_kind() == IntegratorKind::Volpath)),
        ("ENV", b(sh.env)),
        ("OCTAVES", f64::from(r.octaves)),
        ("MOTION", b(sh.motion)),
        constant(v.estimator),
        constant(v.free_flight),
        constant(sh.sampler),
    ]
}

/// An enum's pipeline constant: its WGSL name and the value's code.
fn constant<T: WgslCode>(value: T) -> (&'static str, f64) {
    (T::WGSL_NAME, f64::from(value.wgsl_code()))
}

/// Specialisations that take every value of every constant, each enum value with
/// every other enum value and with all on/off flags both on, both off and
/// alternating (for shader validation).
#[cfg(any(test, feature = "test-support"))]
pub fn covering_set() -> Vec<KernelFeatures> {
    let mut v = Vec::new();
    let shared = |bits: u32, density, n: usize| {
        let bit = |i: u32| bits & (1 << i) != 0;
        SharedFeatures {
            shape_box: bit(0),
            density,
            scatter: bit(1),
            emit: bit(2),
            emission: EmissionKind::ALL[n % 3],
            hg: bit(3),
            pixel_jitter: bit(7),
            env: bit(1),
            sampler: SamplerKind::ALL[n % 3],
            motion: bit(6),
        }
    };
    for density in [DensityKind::Constant, DensityKind::Noise, DensityKind::Grid, DensityKind::Sparse] {
        for light in [LightKind::ClosedForm, LightKind::Marched, LightKind::Baked] {
            for termination in [Termination::None, Termination::Cutoff, Termination::Roulette] {
                for bits in [0u32, 0xFF, 0xAA, 0x55] {
                    let bit = |i: u32| bits & (1 << i) != 0;
                    v.push(KernelFeatures {
                        shared: shared(bits, density, v.len()),
                        integrator: IntegratorFeatures::RayMarch(RayMarchFeatures {
                            light,
                            termination,
                            backward: bit(4),
                            energy_conserving: bit(5),
                            jitter: bit(6),
                            // Not a pipeline constant: the GPU never skips.
                            skip_empty: false,
                            octaves: if bit(5) { 3 } else { 1 },
                        }),
                    });
                }
            }
        }
        // volpath: every estimator with each density, with and without the
        // environment, emission and HG; each free flight with each estimator.
        for (k, estimator) in
            [TransmittanceEstimator::Ratio, TransmittanceEstimator::Delta, TransmittanceEstimator::ResidualRatio]
                .into_iter()
                .enumerate()
        {
            for (j, bits) in [0u32, 0xFF, 0xAA, 0x55].into_iter().enumerate() {
                let free_flight = FreeFlight::ALL[(j + k) % 2];
                v.push(KernelFeatures {
                    shared: SharedFeatures { scatter: true, ..shared(bits, density, v.len()) },
                    integrator: IntegratorFeatures::Volpath(VolpathFeatures { estimator, free_flight }),
                });
            }
        }
    }
    v
}
