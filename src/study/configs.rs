//! The sweep: which settings a study tries on a scene, each as overrides of its
//! scene keys, grouped by the trade it measures.
//!
//! How it works: every ray-marcher configuration sets `render.integrator =
//! "ray_march"` (so a volpath scene is studied with the marcher too), and every
//! volpath one `render.integrator = "volpath"`. Each group says which reference
//! its rows are compared with ([`Group::reference`]): the single-scattering rows
//! (the marcher, volpath at `max_bounces = 1`, its shadow-ray estimators and
//! majorant resolutions) with the converged ray marcher, the bounce sweep with
//! volpath at [`BOUNCE_REFERENCE`] bounces, since light that scattered more than
//! once is not in the marcher's image. The volpath groups come after the
//! marcher's, so the first configurations are the same as before.
//!
//! Every row but the sampler group's renders with the scene's own
//! `render.sampler` (its default where the scene names none); the sampler group sets each
//! [`SamplerKind`] in turn at the scene's own settings, and the skip-empty pair
//! (heterogeneous media) sets `render.skip_empty` both ways at the scene's
//! settings: the same image, so the pair shows the speed at equal error.

use crate::rng::SamplerKind;
use crate::scene::{DensityDesc, Scene, ShapeKind};

/// Which family of settings a configuration belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Step count and quadrature, jittered.
    Steps,
    /// Jitter off.
    NoJitter,
    /// Light steps.
    LightSteps,
    /// Cut-off and roulette.
    Termination,
    /// Baked density or light.
    Bake,
    /// `render.sampler`: independent, Sobol and blue-noise numbers at the
    /// scene's settings.
    Sampler,
    /// `render.skip_empty` on and off at the scene's settings (heterogeneous
    /// media): the same image at two speeds.
    SkipEmpty,
    /// volpath at one bounce (single scattering), against the ray marcher.
    Volpath,
    /// volpath's shadow-ray transmittance estimators (heterogeneous media).
    Transmittance,
    /// volpath's majorant grid resolution (heterogeneous media).
    Majorant,
    /// volpath's max_bounces, against volpath at [`BOUNCE_REFERENCE`] bounces.
    Bounces,
}

/// The image a group's rows are compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceKind {
    /// The converged ray marcher (single scattering): [`super::reference`].
    Marcher,
    /// volpath at [`BOUNCE_REFERENCE`] bounces: [`super::bounce_reference`].
    Bounces,
}

/// The max_bounces of the bounce sweep's reference (and its last row).
pub const BOUNCE_REFERENCE: u32 = 64;

impl Group {
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Group::Steps => "steps",
            Group::NoJitter => "no jitter",
            Group::LightSteps => "light steps",
            Group::Termination => "termination",
            Group::Bake => "bake",
            Group::Sampler => "sampler",
            Group::SkipEmpty => "skip empty",
            Group::Volpath => "volpath",
            Group::Transmittance => "transmittance",
            Group::Majorant => "majorant",
            Group::Bounces => "bounces",
        }
    }

    /// Every group, in the order of the sweep.
    pub const ALL: [Group; 11] = [
        Group::Steps,
        Group::NoJitter,
        Group::LightSteps,
        Group::Termination,
        Group::Bake,
        Group::Sampler,
        Group::SkipEmpty,
        Group::Volpath,
        Group::Transmittance,
        Group::Majorant,
        Group::Bounces,
    ];

    /// What this group's rows are compared with.
    pub fn reference(&self) -> ReferenceKind {
        if *self == Group::Bounces { ReferenceKind::Bounces } else { ReferenceKind::Marcher }
    }

    /// True for the groups rendered by volpath.
    pub fn is_volpath(&self) -> bool {
        matches!(self, Group::Volpath | Group::Transmittance | Group::Majorant | Group::Bounces)
    }
}

/// One configuration of the sweep.
#[derive(Clone, Debug)]
pub struct Config {
    /// Label for tables.
    pub label: String,
    /// Family.
    pub group: Group,
    /// Overrides on top of the scene.
    pub overrides: Vec<String>,
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The overrides that make a configuration volpath at `max_bounces`, then `extra`.
fn volpath(max_bounces: u32, extra: &[String]) -> Vec<String> {
    ["render.integrator=volpath".to_string(), format!("render.max_bounces={max_bounces}")]
        .into_iter()
        .chain(extra.iter().cloned())
        .collect()
}

/// The sweep for a scene: the ray marcher's groups, then volpath's.
pub fn configs(scene: &Scene, quick: bool) -> Vec<Config> {
    let mut v = marcher_configs(scene, quick);
    for c in &mut v {
        c.overrides.push("render.integrator=ray_march".into());
    }
    v.extend(volpath_configs(scene));
    v
}

/// volpath's groups. The single-scattering ones keep the scene's other volpath
/// settings (the default ratio tracking and majorant resolution 16, unless the
/// scene says otherwise) but the one they vary.
pub fn volpath_configs(scene: &Scene) -> Vec<Config> {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let mut v = vec![Config { label: "volpath, 1 bounce".into(), group: Group::Volpath, overrides: volpath(1, &[]) }];
    if heterogeneous {
        for (est, name) in [("delta", "delta"), ("ratio", "ratio"), ("residual_ratio", "residual ratio")] {
            v.push(Config {
                label: format!("volpath, 1 bounce, {name} tracking"),
                group: Group::Transmittance,
                overrides: volpath(1, &[format!("render.transmittance={est}")]),
            });
        }
        for res in [4, 8, 16, 32, 64] {
            let cells = if cubic_bounds(scene) { format!("{res}^3") } else { format!("{res} along the longest axis") };
            v.push(Config {
                label: format!("volpath, 1 bounce, majorant {cells}"),
                group: Group::Majorant,
                overrides: volpath(1, &[format!("render.majorant_res={res}")]),
            });
        }
    }
    if scene.medium.sigma_s.max_channel() > 0.0 {
        for b in [1, 2, 4, 8, BOUNCE_REFERENCE] {
            v.push(Config {
                label: format!("volpath, max_bounces {b}"),
                group: Group::Bounces,
                overrides: volpath(b, &[]),
            });
        }
    }
    v
}

/// The volume's bounds are a cube (a sphere, or a box with equal sides): the
/// majorant grid then has `majorant_res` cells along every axis.
fn cubic_bounds(scene: &Scene) -> bool {
    let v = &scene.volume;
    match v.shape.unwrap_or_default() {
        ShapeKind::Sphere => true,
        ShapeKind::Box => {
            let (lo, hi) = (v.min.unwrap_or([-1.0; 3]), v.max.unwrap_or([1.0; 3]));
            let e: Vec<f64> = (0..3).map(|i| hi[i] - lo[i]).collect();
            e.iter().all(|x| (x - e[0]).abs() <= 1e-9 * e[0].abs())
        }
    }
}

/// The ray marcher's groups: steps, jitter, light steps, bakes, termination,
/// then the samplers and the skip-empty pair.
fn marcher_configs(scene: &Scene, quick: bool) -> Vec<Config> {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let noise = matches!(scene.medium.density, DensityDesc::Noise(_));
    let vdb = matches!(scene.medium.density, DensityDesc::Vdb(_));
    let steps: Vec<u32> = if quick { vec![1, 4, 16, 64, 256] } else { (0..=10).map(|k| 1 << k).collect() };
    let mut v = Vec::new();
    for q in ["riemann", "energy_conserving"] {
        for &n in &steps {
            v.push(Config {
                label: format!("{q} {n} steps"),
                group: Group::Steps,
                overrides: vec![
                    format!("render.quadrature={q}"),
                    format!("render.steps={n}"),
                    "render.termination=none".into(),
                ],
            });
        }
        v.push(Config {
            label: format!("{q} 64 steps, no jitter"),
            group: Group::NoJitter,
            overrides: vec![
                format!("render.quadrature={q}"),
                "render.steps=64".into(),
                "render.jitter=false".into(),
                "render.termination=none".into(),
            ],
        });
    }
    if heterogeneous {
        let ls: &[u32] = if quick { &[2, 8, 32] } else { &[1, 2, 4, 8, 16, 32, 64] };
        for &n in ls {
            v.push(Config {
                label: format!("{n} light steps (marched)"),
                group: Group::LightSteps,
                overrides: vec![
                    format!("render.light_steps={n}"),
                    "render.bake_light=0".into(),
                    "render.auto_bake=false".into(),
                    "render.termination=none".into(),
                ],
            });
        }
        if vdb {
            // What the auto bake chooses, against the sparse grid with the
            // light baked by hand at the old default of an opened file.
            v.push(Config {
                label: "auto bake (dense copy, light at 4 cells a voxel)".into(),
                group: Group::Bake,
                overrides: strings(&["render.auto_bake=true", "render.bake_light=0", "render.termination=none"]),
            });
            v.push(Config {
                label: "sparse grid, light baked at 128 by hand".into(),
                group: Group::Bake,
                overrides: strings(&["render.auto_bake=false", "render.bake_light=128", "render.termination=none"]),
            });
        }
        for res in [32, 64, 128] {
            v.push(Config {
                label: format!("light baked at {res}"),
                group: Group::Bake,
                overrides: vec![
                    format!("render.bake_light={res}"),
                    "render.light_steps=64".into(),
                    "render.termination=none".into(),
                ],
            });
        }
        if noise {
            for res in [32, 64, 128] {
                v.push(Config {
                    label: format!("density baked at {res}"),
                    group: Group::Bake,
                    overrides: vec![format!("render.bake_density={res}"), "render.termination=none".into()],
                });
            }
        }
    }
    let thresholds: &[&str] = if quick { &["0.3", "0.05"] } else { &["0.5", "0.2", "0.05", "0.01"] };
    for thr in thresholds {
        v.push(Config {
            label: format!("cut-off below {thr}"),
            group: Group::Termination,
            overrides: strings(&["render.termination=cutoff", &format!("render.roulette_threshold={thr}")]),
        });
        for d in ["2", "10"] {
            v.push(Config {
                label: format!("roulette below {thr}, d {d}"),
                group: Group::Termination,
                overrides: strings(&[
                    "render.termination=roulette",
                    &format!("render.roulette_threshold={thr}"),
                    &format!("render.roulette_d={d}"),
                ]),
            });
        }
    }
    for k in SamplerKind::ALL {
        v.push(Config {
            label: format!("sampler {}", k.name()),
            group: Group::Sampler,
            overrides: vec![format!("render.sampler={}", k.name())],
        });
    }
    if heterogeneous {
        for on in [true, false] {
            v.push(Config {
                label: format!("skip_empty {on}"),
                group: Group::SkipEmpty,
                overrides: vec![format!("render.skip_empty={on}")],
            });
        }
    }
    v
}
