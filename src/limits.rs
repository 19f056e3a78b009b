//! Every numeric limit of volscope, in one place: the ranges scene validation
//! accepts, the clamps and switches the integrators apply, the GPU's workgroup
//! size, and the ranges the viewer's controls offer.
//!
//! How it works: the renderers and the validation read these constants directly.
//! The WGSL side gets the same values from `gpu::prelude::wgsl_prelude`, prepended to
//! every shader module (see `gpu::shaders`), so no number is copied into a shader
//! by hand. The viewer takes its slider ranges from [`panel`], and a test holds
//! every panel range inside the range the validation accepts, so a control can
//! never be dragged to a value the renderer refuses.

use std::ops::RangeInclusive;

/// Largest coefficient, density, irradiance, emission or background accepted.
/// Products of such values with phase values (at most ~4e13 at |g| = 1 - 6e-8)
/// and step lengths stay far below f32's 3.4e38, which keeps every pixel finite.
pub const MAX_VALUE: f64 = 1e12;
/// Largest |coordinate| of the camera and volume.
pub const MAX_COORD: f64 = 1e6;
/// Subsegments per ray (camera or light) accepted.
pub const STEPS: RangeInclusive<u32> = 1..=MAX_STEPS;
/// Most subsegments per ray (camera or light).
pub const MAX_STEPS: u32 = 1_000_000;
/// Bake resolutions accepted along the longest axis; 0 (off) is accepted too. A
/// grid needs two voxels per axis to interpolate between.
pub const BAKE_RES: RangeInclusive<u32> = 2..=1024;
/// Vertical field of view in degrees.
pub const FOV_Y_DEG: RangeInclusive<f64> = 0.01..=179.0;
/// PNG exposure in stops.
pub const EXPOSURE_STOPS: RangeInclusive<f64> = -64.0..=64.0;
/// Subsegment length (`render.step_length`).
pub const STEP_LENGTH: RangeInclusive<f64> = 1e-9..=MAX_COORD;
/// The termination threshold (a transmittance).
pub const ROULETTE_THRESHOLD: RangeInclusive<f64> = 0.0..=1.0;
/// Roulette's d (survival probability 1/d).
pub const ROULETTE_D: RangeInclusive<f64> = 1.0..=MAX_VALUE;
/// Noise octaves.
pub const NOISE_OCTAVES: RangeInclusive<u32> = 1..=16;
/// Noise base frequency (cycles per unit).
pub const NOISE_FREQUENCY: RangeInclusive<f64> = 1e-6..=1e6;
/// Frequency ratio between octaves.
pub const NOISE_LACUNARITY: RangeInclusive<f64> = 1e-3..=16.0;
/// Amplitude ratio between octaves.
pub const NOISE_GAIN: RangeInclusive<f64> = 0.0..=4.0;
/// Added to the fBm before the clamp at 0.
pub const NOISE_OFFSET: RangeInclusive<f64> = -16.0..=16.0;
/// Normalised radii of the falloff.
pub const NOISE_FALLOFF: RangeInclusive<f64> = 0.0..=16.0;

/// Most octaves of the ray marcher's multiple-scattering approximation
/// (`render.octaves`). Each is one more exponential per sample and one more
/// phase value per ray, kept in a fixed array on both backends (WGSL arrays in
/// a function need a constant size); with the fitted a < 1 an octave beyond
/// the eighth weighs a^8 < 1 % of the first, below what the fit can tell.
pub const MAX_OCTAVES: usize = 8;
/// `render.max_bounces` accepted (volpath). A path this long is ended by
/// roulette long before; the bound only keeps the counter far from overflow.
pub const MAX_BOUNCES: std::ops::RangeInclusive<i64> = 0..=1_000_000;
/// `render.majorant_res`: majorant cells along the volume's longest axis. 1 is
/// one bound for the whole volume; 256^3 cells of 8 bytes is 128 MiB, beyond
/// which a finer majorant saves no lookups that the grid's own resolution allows.
pub const MAJORANT_RES: std::ops::RangeInclusive<i64> = 1..=256;
/// Empty-space skipping (`render.skip_empty`) walks the majorant grid only
/// where at least this fraction of the cells inside the volume is empty. Below
/// it the walk costs more than the lookups it saves: measured on the 2-core
/// development machine, the walk of a 32^3 grid made `scratchapixel_noise`
/// (1.4 % of its subsegments in empty cells) 16 % slower, while `baked_cloud`
/// (55 % of its subsegments) got 11 % faster (docs/benchmarks.md). Since the
/// dense grid's lookups run eight at a time, `baked_cloud` breaks even and the
/// sparse grid of `vdb_plume` (scalar lookups) gains 19 % (docs/sampling.md).
pub const SKIP_EMPTY_MIN_FRACTION: f32 = 0.25;
/// `render.majorant_scale`: the factor applied to every majorant.
pub const MAJORANT_SCALE: RangeInclusive<f64> = 1.0..=1e6;
/// `render.velocity_scale`: the file's velocity unit in world units per
/// second; wide enough for any tool's unit (Blender's is 2.5 voxels: 1e-2 to
/// 1e-1 for common domains; per frame at 24 fps is 24), and > 0 (a zero
/// scale is shutter 0's job).
pub const VELOCITY_SCALE: RangeInclusive<f64> = 1e-9..=1e9;
/// volpath warns (it does not refuse: the image is right, only slow) above this
/// majorant optical depth across the volume: about that many tentative
/// collisions, each a density lookup, on a ray through loose majorant cells.
/// The densest preset, `ms_cloud`, is at 205. `baked_cloud` with sigma_a =
/// 1e4 (a depth of 3.3e5) took 0.06 s for a 16x16 frame here (about a minute
/// at 512x512 by pixel count), 0.21 s at 3.3e6 and 1.5 s at 3.3e7.
pub const VOLPATH_WARN_OPTICAL_DEPTH: f32 = 1e5;
/// Scattering events after which volpath plays Russian roulette on the path
/// throughput (survival probability min(1, max channel of the throughput with
/// the albedo left out: see `integrator::volpath`). Three bounces carry most of
/// the light of a thin medium at full weight; after them a dim path is ended
/// early at no bias.
pub const PATH_ROULETTE_AFTER: u32 = 3;
/// K, the highest scattering order an `OrderAccumulator` keeps in a layer of
/// its own (orders above it share one "rest" layer). A layer is an f64 RGB sum,
/// 24 bytes a pixel, and there are K + 2 of them per kind (light, and emission
/// where the medium emits): K = 64 is 1.6 KB a pixel for light, 415 MB at
/// 512x512. 64 is `ms_cloud`'s `render.max_bounces`, where its rest is empty.
pub const ORDER_MAX: RangeInclusive<u32> = 0..=64;
/// The K that viewers and tools use unless told otherwise: the smallest of 4,
/// 8, 16, 32, 64 whose rest layer holds under 1 % of `ms_cloud`'s light. At
/// 128x128 and 256 frames its light above order K is 22.2 % (K = 4), 11.9 %
/// (8), 4.0 % (16), 0.62 % (32): docs/volpath.md, "Orders and albedo". 816
/// bytes a pixel for light, 214 MB at 512x512.
pub const ORDER_DEFAULT: u32 = 32;
/// Largest allocation of order layers accepted (4 GiB): a resolution and K
/// that ask for more are refused with their sizes in the message rather than
/// failing in the allocator (4 GiB holds K = 64 at 1646x1646, light only).
pub const ORDER_MAX_BYTES: usize = 4 << 30;
/// Ratio tracking plays roulette once every channel of its running
/// transmittance estimate is below this (survive with [`SHADOW_ROULETTE_SURVIVE`],
/// divided by it): the rest of a nearly opaque shadow ray is not worth its lookups.
pub const SHADOW_ROULETTE_BELOW: f32 = 0.05;
/// Survival probability of a shadow ray's roulette.
pub const SHADOW_ROULETTE_SURVIVE: f32 = 0.75;
/// Relative padding of every majorant and minorant: the trilinear blend and the
/// noise's falloff are computed in f32 and may exceed the exact bound of their
/// inputs by a few ulps (2^-23 = 1.2e-7 each); 1e-5 covers them with room.
pub const MAJORANT_PAD: f32 = 1e-5;

/// Densities are clamped to this before use: any larger value is already opaque
/// over 1e-20 units, and the clamp keeps d * sigma (sigma <= 1e12) finite in f32.
pub const MAX_DENSITY: f32 = 1e24;

/// Optical thickness below which the energy-conserving weight uses its series
/// (both backends), and below which the GPU's subsegment attenuation uses its
/// Taylor series instead of `exp` (the GPU only: the CPU's `expf` is correctly
/// rounded there, Vulkan's `exp` may be off by 3 + 2|x| ulp). At x = 0.03 the
/// weight series' truncation error is x^4/120 = 7e-9 relative and the direct
/// form's cancellation error 6e-8 / 0.03 = 2e-6 relative.
pub const SERIES_BELOW: f32 = 0.03;

/// Threads per GPU workgroup along x and y (`@workgroup_size(WORKGROUP_SIZE,
/// WORKGROUP_SIZE, 1)` in the shaders).
pub const WORKGROUP_SIZE: u32 = 8;

/// Threads per workgroup of the one-dimensional test kernels
/// (`shaders/kernels.wgsl`).
pub const KERNEL_WORKGROUP_SIZE: u32 = 64;

/// The ranges the viewer's controls offer: each inside what validation accepts
/// (a test checks it), narrower where a slider would be unusable otherwise.
/// Quantities that span decades get a [`panel::LogRail`] (the viewer's
/// logarithmic slider); the others a plain range.
pub mod panel {
    use std::ops::RangeInclusive;

    /// What a logarithmic control (the viewer's `log_slider`) may reach: equal
    /// drags multiply the value by equal ratios between `min_positive` and
    /// `max`, 0 sits at the rail's left end when `zero` allows it, and the rail
    /// shows `decades` of that reach at once, placed around the value of the
    /// scene as loaded (so that a drag moves the value a few percent per pixel
    /// whatever its magnitude).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct LogRail {
        /// Smallest positive value the rail shows.
        pub min_positive: f64,
        /// Largest value the rail shows and a typed value may take.
        pub max: f64,
        /// Whether 0 is offered: at the rail's left end, and typed.
        pub zero: bool,
        /// Decades the rail shows at once; `f64::INFINITY` shows the whole reach
        /// whatever the scene (a count or length whose reach fits every preset).
        pub decades: f64,
    }

    impl LogRail {
        /// What may be typed into the control: from 0 (or the smallest positive
        /// value) to the largest.
        pub const fn typed(&self) -> RangeInclusive<f64> {
            RangeInclusive::new(if self.zero { 0.0 } else { self.min_positive }, self.max)
        }
    }

    /// Three decades around the loaded value: 24 points of drag on egui's
    /// 100-point slider (84 points of travel between the handle's end
    /// positions) are then 0.86 decade (x7.2), where the eight decades of the
    /// old 0..100 slider made them x200. Typing reaches the rest.
    const DECADES_SHOWN: f64 = 3.0;

    /// sigma_a and sigma_s (grey and per channel), the density and the density
    /// scales, emission strength, irradiance, the background's radiance and the
    /// blackbody intensity: all per-unit-length or radiometric magnitudes that
    /// the presets spread from 0.01 to 26, with 0 meaning none. Eight decades
    /// of reach, three shown around the scene's value.
    pub const VALUE: LogRail = LogRail { min_positive: 1e-4, max: 1e4, zero: true, decades: DECADES_SHOWN };
    /// Largest |g| the slider offers (the renderer accepts any |g| < 1).
    pub const G_ABS_MAX: f64 = 0.999;
    /// Camera steps.
    pub const STEPS: LogRail = LogRail { min_positive: 1.0, max: 4096.0, zero: false, decades: f64::INFINITY };
    /// A fixed step length, in scene units (the presets' volumes are about 2
    /// across: from 1000 steps per chord to 1).
    pub const STEP_LENGTH: LogRail = LogRail { min_positive: 0.002, max: 2.0, zero: false, decades: f64::INFINITY };
    /// Light steps.
    pub const LIGHT_STEPS: LogRail = LogRail { min_positive: 1.0, max: 512.0, zero: false, decades: f64::INFINITY };
    /// Bake resolutions, when baking is on (off is a checkbox, not 0 cells).
    pub const BAKE_RES: LogRail = LogRail { min_positive: 2.0, max: 512.0, zero: false, decades: f64::INFINITY };
    /// Noise frequency, cycles per scene unit.
    pub const NOISE_FREQUENCY: LogRail = LogRail { min_positive: 0.1, max: 20.0, zero: false, decades: f64::INFINITY };
    /// Noise octaves.
    pub const NOISE_OCTAVES: RangeInclusive<u32> = 1..=10;
    /// Noise lacunarity.
    pub const NOISE_LACUNARITY: RangeInclusive<f64> = 1.0..=4.0;
    /// Noise gain.
    pub const NOISE_GAIN: RangeInclusive<f64> = 0.0..=1.0;
    /// Noise offset.
    pub const NOISE_OFFSET: RangeInclusive<f64> = -1.0..=1.0;
    /// Falloff radii.
    pub const NOISE_FALLOFF: RangeInclusive<f64> = 0.0..=2.0;
    /// Termination threshold: a transmittance, but one whose useful values
    /// span decades (the default 0.001, lesson 7's 0.1), so logarithmic, with
    /// 0 (never terminate) at the left end.
    pub const ROULETTE_THRESHOLD: LogRail =
        LogRail { min_positive: 1e-4, max: 1.0, zero: true, decades: DECADES_SHOWN };
    /// Roulette d.
    pub const ROULETTE_D: LogRail = LogRail { min_positive: 1.0, max: 100.0, zero: false, decades: f64::INFINITY };
    /// Kelvin per grid unit of blackbody emission (T = (value - offset) * scale).
    pub const KELVIN_SCALE: LogRail = LogRail { min_positive: 1e-2, max: 1e4, zero: false, decades: DECADES_SHOWN };
    /// The blackbody offset, in grid units (linear: an offset).
    pub const KELVIN_OFFSET: RangeInclusive<f64> = -5e3..=5e3;
    /// Exposure in stops.
    pub const EXPOSURE_STOPS: RangeInclusive<f64> = -10.0..=10.0;
    /// Vertical field of view in degrees.
    pub const FOV_Y_DEG: RangeInclusive<f64> = 5.0..=120.0;
    /// Render resolution per axis, in pixels.
    pub const RESOLUTION_PX: RangeInclusive<u32> = 16..=4096;
    /// Samples per pixel to stop at.
    pub const MAX_SPP: RangeInclusive<u32> = 1..=65536;
    /// Max bounces slider, 0 at its left end; larger values can be typed into
    /// volpath's own field.
    pub const MAX_BOUNCES: LogRail = LogRail { min_positive: 1.0, max: 100_000.0, zero: true, decades: f64::INFINITY };
    /// Majorant resolution slider.
    pub const MAJORANT_RES: LogRail = LogRail { min_positive: 1.0, max: 128.0, zero: false, decades: f64::INFINITY };
    /// Majorant scale slider.
    pub const MAJORANT_SCALE: LogRail = LogRail { min_positive: 1.0, max: 100.0, zero: false, decades: f64::INFINITY };
    /// Velocity scale slider: Blender's 2.5 voxels (about 0.005 to 0.5) to
    /// per frame at high frame rates (120).
    pub const VELOCITY_SCALE: LogRail = LogRail { min_positive: 1e-3, max: 1e3, zero: false, decades: DECADES_SHOWN };
    /// Gain of the difference view.
    pub const DIFFERENCE_GAIN: LogRail =
        LogRail { min_positive: 1.0, max: 1000.0, zero: false, decades: f64::INFINITY };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inside<T: PartialOrd + std::fmt::Debug>(name: &str, panel: &RangeInclusive<T>, accepted: &RangeInclusive<T>) {
        assert!(
            accepted.contains(panel.start()) && accepted.contains(panel.end()),
            "the panel's {name} range {panel:?} leaves the accepted range {accepted:?}"
        );
    }

    /// A u32 range as reals, for comparing with a rail's reach.
    fn reals(r: &RangeInclusive<u32>) -> RangeInclusive<f64> {
        f64::from(*r.start())..=f64::from(*r.end())
    }

    #[test]
    fn every_panel_range_lies_inside_what_validation_accepts() {
        inside("octaves", &panel::NOISE_OCTAVES, &NOISE_OCTAVES);
        let values = 0.0..=MAX_VALUE;
        let bounces = *MAX_BOUNCES.start() as f64..=*MAX_BOUNCES.end() as f64;
        let majorant_res = *MAJORANT_RES.start() as f64..=*MAJORANT_RES.end() as f64;
        let rails = [
            ("values", panel::VALUE, values.clone()),
            ("steps", panel::STEPS, reals(&STEPS)),
            ("light steps", panel::LIGHT_STEPS, reals(&STEPS)),
            ("step length", panel::STEP_LENGTH, STEP_LENGTH),
            ("bake resolution", panel::BAKE_RES, reals(&BAKE_RES)),
            ("frequency", panel::NOISE_FREQUENCY, NOISE_FREQUENCY),
            ("threshold", panel::ROULETTE_THRESHOLD, ROULETTE_THRESHOLD),
            ("d", panel::ROULETTE_D, ROULETTE_D),
            ("kelvin scale", panel::KELVIN_SCALE, values.clone()),
            ("max bounces", panel::MAX_BOUNCES, bounces),
            ("majorant resolution", panel::MAJORANT_RES, majorant_res),
            ("majorant scale", panel::MAJORANT_SCALE, MAJORANT_SCALE),
            ("velocity scale", panel::VELOCITY_SCALE, VELOCITY_SCALE),
            ("difference gain", panel::DIFFERENCE_GAIN, 0.0..=f64::from(f32::MAX)),
        ];
        for (name, rail, accepted) in rails {
            assert!(
                rail.min_positive > 0.0 && rail.max > rail.min_positive && rail.decades > 0.0,
                "the {name} rail {rail:?} has no logarithmic reach"
            );
            inside(name, &rail.typed(), &accepted);
        }
        let reals = [
            ("lacunarity", &panel::NOISE_LACUNARITY, &NOISE_LACUNARITY),
            ("gain", &panel::NOISE_GAIN, &NOISE_GAIN),
            ("offset", &panel::NOISE_OFFSET, &NOISE_OFFSET),
            ("falloff", &panel::NOISE_FALLOFF, &NOISE_FALLOFF),
            ("exposure", &panel::EXPOSURE_STOPS, &EXPOSURE_STOPS),
            ("fov", &panel::FOV_Y_DEG, &FOV_Y_DEG),
            ("kelvin offset", &panel::KELVIN_OFFSET, &(-MAX_VALUE..=MAX_VALUE)),
        ];
        for (name, p, a) in reals {
            inside(name, p, a);
        }
        const { assert!(panel::G_ABS_MAX < 1.0) };
    }
}
