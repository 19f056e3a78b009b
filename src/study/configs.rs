//! The sweep: which settings a study tries on a scene, each as overrides of its
//! scene keys, grouped by the trade it measures.

use crate::scene::{DensityDesc, Scene};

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
}

impl Group {
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Group::Steps => "steps",
            Group::NoJitter => "no jitter",
            Group::LightSteps => "light steps",
            Group::Termination => "termination",
            Group::Bake => "bake",
        }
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

/// The sweep for a scene.
pub fn configs(scene: &Scene, quick: bool) -> Vec<Config> {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let noise = matches!(scene.medium.density, DensityDesc::Noise(_));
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
                    "render.termination=none".into(),
                ],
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
    v
}
