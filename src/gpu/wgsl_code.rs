//! The numbers by which Rust enums cross into WGSL, written once.
//!
//! How it works: every enum that a shader branches on implements [`WgslCode`]:
//! its WGSL name prefix, every value, and each value's code and name. The GPU
//! turns a value into a pipeline constant with [`WgslCode::wgsl_code`]
//! (`gpu::pipeline_constants`), and [`wgsl_constants`] writes a named constant
//! per value (`const DENSITY_KIND_GRID: u32 = 2u;`) into the prelude that
//! [`super::prelude`] puts before every shader, so WGSL compares against
//! names (`DENSITY_KIND == DENSITY_KIND_GRID`), never against a number of its
//! own. A test holds the codes of each enum to 0, 1, 2, ... in the order of
//! [`WgslCode::ALL`].

use crate::display::CompareMode;
use crate::emission::EmissionKind;
use crate::integrator::{DensityKind, LightKind};
use crate::rng::SamplerKind;
use crate::scene::{FreeFlight, Termination, Tonemap, TransmittanceEstimator};

/// An enum a shader branches on.
pub trait WgslCode: Copy + 'static {
    /// The WGSL name of the constant (or uniform field) that carries it, and
    /// the prefix of its values' names: `DENSITY_KIND`.
    const WGSL_NAME: &'static str;
    /// Every value, in code order.
    const ALL: &'static [Self];
    /// The value's code.
    fn wgsl_code(self) -> u32;
    /// The value's name after the prefix, upper case: `GRID`.
    fn wgsl_value_name(self) -> &'static str;
}

macro_rules! wgsl_codes {
    ($ty:ty, $name:literal, [$($value:ident => $code:literal $vname:literal),+ $(,)?]) => {
        impl WgslCode for $ty {
            const WGSL_NAME: &'static str = $name;
            const ALL: &'static [Self] = &[$(<$ty>::$value),+];
            #[inline]
            fn wgsl_code(self) -> u32 {
                match self {
                    $(<$ty>::$value => $code),+
                }
            }
            fn wgsl_value_name(self) -> &'static str {
                match self {
                    $(<$ty>::$value => $vname),+
                }
            }
        }
    };
}

wgsl_codes!(DensityKind, "DENSITY_KIND", [Constant => 0 "CONSTANT", Noise => 1 "NOISE", Grid => 2 "GRID", Sparse => 3 "SPARSE"]);
wgsl_codes!(LightKind, "LIGHT_KIND", [ClosedForm => 0 "CLOSED_FORM", Marched => 1 "MARCHED", Baked => 2 "BAKED"]);
wgsl_codes!(EmissionKind, "EMISSION_KIND", [Constant => 0 "CONSTANT", Blackbody => 1 "BLACKBODY", GridScale => 2 "GRID_SCALE"]);
wgsl_codes!(Termination, "TERMINATION", [None => 0 "NONE", Cutoff => 1 "CUTOFF", Roulette => 2 "ROULETTE"]);
wgsl_codes!(TransmittanceEstimator, "ESTIMATOR", [Ratio => 0 "RATIO", Delta => 1 "DELTA", ResidualRatio => 2 "RESIDUAL_RATIO"]);
wgsl_codes!(FreeFlight, "FREE_FLIGHT", [Delta => 0 "DELTA", Decomposition => 1 "DECOMPOSITION"]);
wgsl_codes!(SamplerKind, "SAMPLER", [Independent => 0 "INDEPENDENT", Sobol => 1 "SOBOL", BlueNoise => 2 "BLUE_NOISE"]);
wgsl_codes!(CompareMode, "COMPARE", [Off => 0 "OFF", Difference => 1 "DIFFERENCE", Split => 2 "SPLIT"]);
wgsl_codes!(Tonemap, "TONEMAP", [Clamp => 0 "CLAMP", Reinhard => 1 "REINHARD"]);

/// `const PREFIX_VALUE: u32 = CODEu;` for every value of `T`.
fn constants_of<T: WgslCode>(out: &mut String) {
    for v in T::ALL {
        out.push_str(&format!("const {}_{}: u32 = {}u;\n", T::WGSL_NAME, v.wgsl_value_name(), v.wgsl_code()));
    }
}

/// The named code of every value of every enum that crosses into WGSL.
pub fn wgsl_constants() -> String {
    let mut s = String::new();
    constants_of::<DensityKind>(&mut s);
    constants_of::<LightKind>(&mut s);
    constants_of::<EmissionKind>(&mut s);
    constants_of::<Termination>(&mut s);
    constants_of::<TransmittanceEstimator>(&mut s);
    constants_of::<FreeFlight>(&mut s);
    constants_of::<SamplerKind>(&mut s);
    constants_of::<CompareMode>(&mut s);
    constants_of::<Tonemap>(&mut s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense<T: WgslCode + std::fmt::Debug>() {
        for (i, v) in T::ALL.iter().enumerate() {
            assert_eq!(v.wgsl_code(), i as u32, "{}: {v:?}", T::WGSL_NAME);
        }
    }

    #[test]
    fn every_enum_is_coded_zero_one_two_in_order() {
        dense::<DensityKind>();
        dense::<LightKind>();
        dense::<EmissionKind>();
        dense::<Termination>();
        dense::<TransmittanceEstimator>();
        dense::<FreeFlight>();
        dense::<SamplerKind>();
        dense::<CompareMode>();
        dense::<Tonemap>();
        // Each enum's ALL holds every value: the ones the rest of the crate lists.
        assert_eq!(SamplerKind::ALL.len(), <SamplerKind as WgslCode>::ALL.len());
        assert_eq!(EmissionKind::ALL.len(), <EmissionKind as WgslCode>::ALL.len());
    }

    #[test]
    fn the_constants_name_each_value() {
        let s = wgsl_constants();
        assert!(s.contains("const DENSITY_KIND_SPARSE: u32 = 3u;\n"), "{s}");
        assert!(s.contains("const ESTIMATOR_RESIDUAL_RATIO: u32 = 2u;\n"), "{s}");
        assert!(s.contains("const FREE_FLIGHT_DECOMPOSITION: u32 = 1u;\n"), "{s}");
        assert!(s.contains("const TONEMAP_REINHARD: u32 = 1u;\n"), "{s}");
    }
}
