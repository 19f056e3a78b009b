//! `volscope study`: measuring what each speed-for-accuracy setting costs and buys.
//!
//! Rays go through pixel centres (`pixel_jitter = false`) in the reference and in
//! every configuration: the study measures the ray integrator, not anti-aliasing,
//! whose sampling noise at the silhouette would otherwise hide every other error.
//!
//! How it works: a reference image is rendered with the most accurate settings
//! volscope affords for the scene (energy-conserving quadrature, many jittered
//! steps, many frames, marched light, no termination); its per-pixel standard
//! error gives the reference's own noise level, below which no error is claimed.
//! For noise densities the reference keeps the scene's density bake (the bench's
//! `--bake-accuracy` table measures that bake against direct noise). Then each
//! configuration of the sweep is rendered twice, for a fixed number of frames and
//! for a fixed time budget, and compared with the reference. Separately, a
//! deterministic sweep (pixel centres, no jitter) against a deterministic
//! reference measures the convergence order of each quadrature.
//!
//! volpath is studied beside the marcher ([`configs::volpath_configs`]): at one
//! bounce (single scattering, the marcher's physics) its rows are compared with
//! the same marcher reference, at equal frames and at equal time, so its noise
//! (unbiased) stands beside the marcher's bias; its shadow-ray estimators and
//! majorant resolutions likewise. The bounce sweep (max_bounces 1 to 64) adds
//! light the marcher's image does not have, so it is compared with volpath at 64
//! bounces instead ([`bounce_reference`]), and reported as mean radiance relative
//! to that image.
//!
//! With [`StudyOptions::gpu`] set, the configurations are timed on the GPU
//! backend (the reference and the order fit stay on the CPU, the reference
//! renderer): the rows then give the GPU's frame times and, since both backends
//! draw the same samples, the same errors.
//!
//! Every row also records a convergence curve during its fixed-time run
//! (relative RMSE at 1, 2, 4, ... frames, [`Row::curve`]), from which the
//! report reads the time to 1 % and to 0.1 % relative RMSE and the fitted
//! slope ([`crate::convergence`]); the sweep's sampler and skip-empty groups
//! ([`Group::Sampler`], [`Group::SkipEmpty`]) are read mostly through those.
//!
//! A volpath scene also gets the denoiser rows ([`denoise_rows`](mod@denoise_rows)):
//! the raw and the denoised image's error and bias at 2, 4, 8, ... frames
//! against the bench's two-half reference, with the rendering and denoise times.
//!
//! A volpath scene also gets the octave-preview rows ([`octave_rows`](mod@octave_rows)):
//! the ray marcher with 1 and with each fitted count of Wrenninge's octaves,
//! its bias and error against volpath and its frame time.
//!
//! The pieces: [`configs`](mod@configs) (what the sweep tries), [`measure`] (rendering the
//! reference and each configuration through [`crate::backend`]), [`report`]
//! (markdown, CSV, the Pareto front), [`plots`] and [`extremes`].

pub mod configs;
pub mod denoise_rows;
pub mod extremes;
pub mod measure;
pub mod octave_rows;
pub mod plots;
pub mod report;

pub use configs::{BOUNCE_REFERENCE, Config, Group, ReferenceKind, configs};
pub use denoise_rows::{DenoiseRow, DenoiseRows, denoise_markdown, denoise_rows};
pub use measure::{
    Convergence, MIN_CURVE_FRAMES, Reference, Row, StudyError, StudyOptions, TIME_TO_TARGETS, bounce_reference,
    bounce_reference_overrides, convergence, measure_config, reference, reference_overrides,
};
pub use octave_rows::{OctaveRow, octave_markdown, octave_rows};
pub use report::{bounces_markdown, csv, markdown, pareto_front, time_to_cell, volpath_markdown};
