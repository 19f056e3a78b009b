//! Lesson 14, where a density field comes from: a smoke simulation. The
//! plume the viewer plays is the smoke solver's density ([`crate::smoke`]),
//! carried by a velocity field that buoyancy and vorticity confinement drive
//! and the pressure projection keeps divergence-free.
//!
//! How it works: the lesson's scene is the `vdb_plume` preset with its density
//! replaced by a live smoke simulation (48 x 64 x 48 cells, so it plays at
//! once) and its blackbody emission reading the solver's temperature. The check
//! does not read the image: it runs a small solver of its own
//! ([`puff_solver`]: [`CHECK_RES`]^3 cells, walls all round, no emitter, no
//! dissipation, a hot puff of smoke in the lower middle) for [`CHECK_STEPS`]
//! steps with the running scene's buoyancy, vorticity, advection, time step and
//! projection settings, and measures after every step the total density, its
//! centre of mass and the velocity's relative divergence ([`run`]). It passes
//! when (a) the mass stays within [`MASS_BOUND`] of the start (nothing adds or
//! removes smoke, so only advection's error changes it), (b) the divergence
//! after every projection is at most [`DIVERGENCE_BOUND`], and (c) the puff's
//! centre of mass rises by more than [`MIN_RISE_CELLS`] ([`verdict`]). [`run`]
//! takes a hook called after each step, so a test can tamper with the state (a
//! source, a broken projection) and see the verdict change. `--figures` writes
//! the plume at three frames ([`plume_frames`]) and the check's mass and
//! divergence per step ([`plots`]).

use super::{CheckInput, CheckResult, Lesson, LessonImages, LessonPlot};
use crate::error::SceneError;
use crate::output::RgbImage;
use crate::plot::{Axis, Chart, Series, Style, Ticks, log_range, palette};
use crate::render_scene::{BakeCache, RenderScene};
use crate::scene::{DensityDesc, Scene, SmokeBoundary, SmokeDesc};
use crate::smoke::Smoke;
use glam::Vec3;

/// Cells per axis of the check's solver: small, so the check runs in well
/// under a second.
pub const CHECK_RES: usize = 24;
/// Steps the check runs (one second at the default 1/24 s).
pub const CHECK_STEPS: usize = 24;
/// The largest relative change of the puff's mass the check accepts. With no
/// source, no dissipation and walls all round the mass could change only by
/// advection's error: semi-Lagrangian and MacCormack lookups are not
/// conservative, and a puff's sharp edges in a buoyant flow on a coarse grid
/// cost the most (the solver's own puff test measured -7.7 % semi-Lagrangian and
/// -4.6 % MacCormack over 24 steps at 32^3; this check measured -5.9 %
/// MacCormack and -10.4 % semi-Lagrangian at 24^3). 15 % passes both and still
/// catches a source: one adding 30 % of the puff over the run gives +30 %.
pub const MASS_BOUND: f64 = 0.15;
/// The least rise of the hot puff's centre of mass over the check, in cells.
/// 1 s at beta (T - T_amb) = 1.8 units/s^2 would lift a free parcel 0.9 units
/// (almost 11 cells); the fluid the puff pushes aside slows it (measured 3.3
/// cells at the defaults, MacCormack). Without buoyancy (beta = 0) the smoke
/// does not rise (measured -0.17 cells: alpha pulls it down).
pub const MIN_RISE_CELLS: f64 = 1.0;
/// The largest relative divergence after a projection the check accepts: the
/// goal of the solver's issue (and its own tests' bound). The projection stops
/// at the scene's `tolerance` (default 1e-4) measured against the velocity
/// entering it; measured again on the projected velocity, whose largest
/// component differs, it need not stay below that (measured: at most 1.0e-4 at
/// the default, as high as the stopping value), so the check holds the goal.
pub const DIVERGENCE_BOUND: f64 = 1e-3;
/// How far above the ambient the check's puff is heated, kelvin.
const PUFF_HEAT_K: f32 = 900.0;
/// The frames [`plume_frames`] renders (each the state after that many steps).
pub const FIGURE_FRAMES: [u32; 3] = [8, 16, 32];

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 14,
    title: "Where density comes from: a simulation",
    text: "So far every density came from a formula (noise) or a file. Files of smoke and fire come from \
           fluid simulations, and volscope has a small one: the box is cut into cells, each holding a \
           density d, a temperature T and a velocity u, and every time step moves them on.\n\n\
           Advection carries what the fluid holds along with it: d and T are looked up where the flow \
           came from a time step ago. Nothing is created or lost by it, so in a closed box the total \
           density should stay the same; the lookups blur and are not exact, which is why the check \
           allows up to 15 %.\n\n\
           Buoyancy is what makes the plume rise: hot gas is pushed up in proportion to how much hotter \
           than the air it is (beta), smoke pulls it down in proportion to its density (alpha). \
           Vorticity confinement puts back the small swirls the blurring takes out, so the plume curls \
           instead of rising as a smooth column.\n\n\
           Smoke does not compress: as much must flow out of a cell as flows in, div u = 0. After the \
           forces, the pressure projection removes the part of u that breaks this, by solving for a \
           pressure whose gradient is that part. The emitter at the base adds smoke and heat each step; \
           the heat glows as a blackbody, so the base of the plume shines orange.",
    formula: "∂d/∂t + u·∇d = 0  (advection; T likewise)\n\
              f = (−α d + β (T − T_amb)) ŷ  (buoyancy)\n\
              f = ε h (N × ω),  ω = ∇ × u  (vorticity confinement)\n\
              u ← u − ∇q,  ∇²q = ∇·u  ⇒  ∇·u = 0  (projection)",
    what_to_try: &[
        "Press play under the image and watch the plume rise; step it a frame at a time to see the \
         swirls form.",
        "Set buoyancy (beta) to 0 in the Medium panel: nothing lifts the smoke, it spreads and sinks, \
         and the check's third item fails.",
        "Raise vorticity to 1.5: the plume curls and breaks up sooner. Set it to 0: a smooth column.",
        "Lower the emitter temperature: the base glows darker and redder, and the plume rises more \
         slowly (less heat, less buoyancy).",
        "Raise the density dissipation: the smoke fades as it rises, a thin plume.",
    ],
    preset: "vdb_plume",
    overrides: &[
        "volume.shape=\"box\"",
        "volume.min=[-0.75, -1, -0.75]",
        "volume.max=[0.75, 1, 0.75]",
        "medium.density={ kind = \"smoke\", resolution = [48, 64, 48] }",
        "medium.emission={ kind = \"blackbody\", grid = \"temperature\", intensity = 15 }",
        "camera.eye=[0, 0, 3.4]",
        "camera.target=[0, 0, 0]",
        "animation.frame=24",
    ],
    probe_at: None,
    check,
    reads_accumulation: false,
    controls: &[
        "medium.density.buoyancy_beta",
        "medium.density.vorticity",
        "medium.density.emitter.temperature_k",
        "medium.density.density_dissipation",
    ],
    compare: None,
    figure_pair: None,
    plots,
    images: Some(LessonImages {
        names: &[
            ("frame8", "the plume after 8 solver steps (1/3 s)"),
            ("frame16", "the plume after 16 steps (2/3 s)"),
            ("frame32", "the plume after 32 steps (4/3 s)"),
        ],
        render: plume_frames,
    }),
};

/// What [`run`] measured: one entry per state, the first before any step.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The total density (sum over cells).
    pub mass: Vec<f64>,
    /// The density-weighted mean height, in cell rows.
    pub height_cells: Vec<f64>,
    /// The velocity's relative divergence, max |div u| h / max |u| (0 at rest).
    pub divergence: Vec<f64>,
    /// The tolerance the projection was asked to stop at.
    pub tolerance: f64,
}

impl Measured {
    /// The mass's relative change from the start to the end.
    pub fn mass_change(&self) -> f64 {
        match (self.mass.first(), self.mass.last()) {
            (Some(&m0), Some(&m1)) if m0 > 0.0 => m1 / m0 - 1.0,
            _ => f64::NAN,
        }
    }

    /// The largest relative divergence after a step.
    pub fn worst_divergence(&self) -> f64 {
        self.divergence.iter().skip(1).copied().fold(0.0, f64::max)
    }

    /// How far the centre of mass rose from the start to the end, cells.
    pub fn rise_cells(&self) -> f64 {
        match (self.height_cells.first(), self.height_cells.last()) {
            (Some(y0), Some(y1)) => y1 - y0,
            _ => f64::NAN,
        }
    }
}

/// The smoke description of `scene`, if its density is a smoke simulation.
pub fn smoke_of(scene: &Scene) -> Option<&SmokeDesc> {
    match &scene.medium.density {
        DensityDesc::Smoke(d) => Some(d),
        _ => None,
    }
}

/// The check's solver: `desc`'s forces, advection, time step and projection on
/// [`CHECK_RES`]^3 cells in [-1, 1]^3, walls all round, no emitter, no
/// dissipation, and a puff of density 1, [`PUFF_HEAT_K`] above the ambient, in
/// the lower middle (a quarter of the box across, from an eighth of its height).
pub fn puff_solver(desc: &SmokeDesc) -> Result<Smoke, SceneError> {
    let mut d = desc.clone();
    d.resolution = [CHECK_RES as u32; 3];
    d.boundary = SmokeBoundary::Closed;
    d.emitter.density_rate = 0.0;
    d.emitter.temperature_k = 0.0;
    d.emitter.velocity = [0.0; 3];
    d.density_dissipation = 0.0;
    d.temperature_dissipation = 0.0;
    let mut sim = Smoke::new(&d, Vec3::splat(-1.0), Vec3::splat(1.0))?;
    let n = CHECK_RES;
    let hot = desc.ambient_temperature_k as f32 + PUFF_HEAT_K;
    let (density, temperature) = sim.fields_mut();
    let across = 3 * n / 8..5 * n / 8;
    for k in across.clone() {
        for j in n / 8..3 * n / 8 {
            for i in across.clone() {
                let o = i + n * (j + n * k);
                density[o] = 1.0;
                temperature[o] = hot;
            }
        }
    }
    Ok(sim)
}

/// The total density and its mean height (cell rows) of `sim`.
fn mass_and_height(sim: &Smoke) -> (f64, f64) {
    let r = sim.resolution();
    let (nx, ny) = (r.x as usize, r.y as usize);
    let (mut mass, mut moment) = (0f64, 0f64);
    for (o, &d) in sim.density().iter().enumerate() {
        let j = (o / nx) % ny;
        mass += f64::from(d);
        moment += f64::from(d) * (j as f64 + 0.5);
    }
    (mass, if mass > 0.0 { moment / mass } else { 0.0 })
}

/// Steps `sim` `steps` times, calling `after_step` on it after each step (the
/// check passes a no-op; tests tamper there), and measures every state.
pub fn run(mut sim: Smoke, steps: usize, mut after_step: impl FnMut(&mut Smoke)) -> Measured {
    let mut m = Measured {
        mass: Vec::with_capacity(steps + 1),
        height_cells: Vec::with_capacity(steps + 1),
        divergence: Vec::with_capacity(steps + 1),
        tolerance: sim.desc().tolerance,
    };
    let mut measure = |sim: &Smoke| {
        let (mass, height) = mass_and_height(sim);
        m.mass.push(mass);
        m.height_cells.push(height);
        m.divergence.push(f64::from(sim.velocity().relative_divergence()));
    };
    measure(&sim);
    for _ in 0..steps {
        sim.step();
        after_step(&mut sim);
        measure(&sim);
    }
    m
}

/// The check's three items on what [`run`] measured, each with its figure.
pub fn verdict(m: &Measured) -> CheckResult {
    let change = m.mass_change();
    let worst = m.worst_divergence();
    let rise = m.rise_cells();
    let mass_ok = change.abs() <= MASS_BOUND;
    let divergence_ok = worst <= DIVERGENCE_BOUND;
    let rise_ok = rise > MIN_RISE_CELLS;
    let mark = |ok: bool| if ok { "ok" } else { "FAILS" };
    let steps = m.mass.len().saturating_sub(1);
    CheckResult::new(
        mass_ok && divergence_ok && rise_ok,
        format!(
            "a hot puff in a closed {CHECK_RES}^3 box, no sources, {steps} steps: (a) advection changed its mass by \
             {:+.2} % (within ±{:.0} %: {}); (b) relative divergence after projection at most {worst:.1e} (bound \
             {DIVERGENCE_BOUND:.0e}, the projection stops at {:.0e}: {}); (c) buoyancy lifted its centre of mass \
             {rise:+.2} cells (more than {MIN_RISE_CELLS:.0}: {})",
            100.0 * change,
            100.0 * MASS_BOUND,
            mark(mass_ok),
            m.tolerance,
            mark(divergence_ok),
            mark(rise_ok)
        ),
    )
}

/// The check's run on `scene`'s smoke settings.
fn measure_scene(scene: &Scene) -> Result<Measured, String> {
    let desc = smoke_of(scene).ok_or("the density is not a smoke simulation: reopen the lesson")?;
    let sim = puff_solver(desc).map_err(|e| e.to_string())?;
    Ok(run(sim, CHECK_STEPS, |_| {}))
}

/// Runs the check's own solver with the running scene's smoke settings.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    Some(match measure_scene(&i.scene.scene) {
        Ok(m) => verdict(&m),
        Err(e) => CheckResult::new(false, e),
    })
}

/// A line of a plot, in the `i`-th colour of the palette.
fn line(i: usize, label: &str, points: Vec<[f64; 2]>) -> Series {
    Series::new(label, points, Style::Line { colour: palette::cycle(i), width_px: 2 })
}

/// The check's mass change and divergence per step, for `scene`'s settings
/// (none when the scene is not a smoke simulation).
pub fn plots(scene: &RenderScene) -> Vec<LessonPlot> {
    let Ok(m) = measure_scene(&scene.scene) else { return Vec::new() };
    let per_step = |values: &[f64], f: fn(f64) -> f64| -> Vec<[f64; 2]> {
        values.iter().enumerate().map(|(s, v)| [s as f64, f(*v)]).collect()
    };
    let m0 = m.mass.first().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let changes: Vec<f64> = m.mass.iter().map(|v| 100.0 * (v / m0 - 1.0)).collect();
    let mut mass = Chart::new(
        format!("Mass of a hot puff in a closed {CHECK_RES}^3 box, no sources"),
        Axis::linear("solver step"),
        Axis::linear("change of the total density from the start (%)"),
    );
    mass.series.push(line(0, "advection's mass change", per_step(&changes, |v| v)));
    let bound = 100.0 * MASS_BOUND;
    mass.series.push(line(1, "the check's bound", vec![[0.0, -bound], [CHECK_STEPS as f64, -bound]]));
    mass.series.push(line(1, "", vec![[0.0, bound], [CHECK_STEPS as f64, bound]]));
    // Step 0 is at rest (divergence 0): the log axis starts after it.
    let after: Vec<f64> = m.divergence.iter().skip(1).copied().chain([m.tolerance, DIVERGENCE_BOUND]).collect();
    let mut div = Chart::new(
        "Relative divergence after each projection",
        Axis::linear("solver step"),
        Axis::log("max |div u| h / max |u|", log_range(after.into_iter()), Ticks::Exponent(0)),
    );
    let projected = m.divergence.iter().enumerate().skip(1).map(|(s, v)| [s as f64, *v]).collect();
    div.series.push(line(0, "after projection", projected));
    let across = |v: f64| vec![[1.0, v], [CHECK_STEPS as f64, v]];
    div.series.push(line(1, "the projection's stopping tolerance", across(m.tolerance)));
    div.series.push(line(2, "the check's bound", across(DIVERGENCE_BOUND)));
    vec![LessonPlot { name: "mass", chart: mass }, LessonPlot { name: "divergence", chart: div }]
}

/// The plume of `scene` at each of [`FIGURE_FRAMES`], rendered on the CPU at
/// `size_px` x `size_px` for `frames` frames; one solver steps through all
/// three (one [`BakeCache`]). A frame that fails to build is black.
fn plume_frames(scene: &RenderScene, size_px: u32, frames: u32) -> Vec<RgbImage> {
    let black = || RgbImage { width: size_px, height: size_px, pixels: vec![Vec3::ZERO; (size_px * size_px) as usize] };
    let mut cache = BakeCache::default();
    FIGURE_FRAMES
        .iter()
        .map(|f| {
            let mut s = scene.scene.clone();
            s.animation.frame = Some(i64::from(*f));
            match RenderScene::build_cached(&s, &crate::AssetSource::Embedded, &mut cache) {
                Ok(b) => crate::backend::cpu::render_image(std::sync::Arc::new(b), size_px, size_px, frames),
                Err(_) => black(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SmokeAdvection;

    fn desc() -> SmokeDesc {
        smoke_of(&LESSON.scene().unwrap()).unwrap().clone()
    }

    fn measure(d: &SmokeDesc, tamper: impl FnMut(&mut Smoke)) -> CheckResult {
        let m = run(puff_solver(d).unwrap(), CHECK_STEPS, tamper);
        let r = verdict(&m);
        eprintln!("{}", r.text);
        r
    }

    #[test]
    fn the_check_passes_on_the_lessons_settings_with_either_advection() {
        for advection in [SmokeAdvection::MacCormack, SmokeAdvection::SemiLagrangian] {
            let r = measure(&SmokeDesc { advection, ..desc() }, |_| {});
            assert!(r.pass, "{advection:?}: {}", r.text);
        }
    }

    #[test]
    fn a_source_fails_the_mass_item() {
        // 30 % of the puff's mass over the run, added at one cell in the middle.
        let d = desc();
        let m0: f32 = puff_solver(&d).unwrap().density().iter().sum();
        let per_step = 0.3 * m0 / CHECK_STEPS as f32;
        let middle = CHECK_RES / 2 + CHECK_RES * (CHECK_RES / 2 + CHECK_RES * (CHECK_RES / 2));
        let r = measure(&d, |s| s.fields_mut().0[middle] += per_step);
        assert!(!r.pass && r.text.contains("(within ±15 %: FAILS)"), "{}", r.text);
    }

    #[test]
    fn a_broken_projection_fails_the_divergence_item() {
        // A velocity pushed into one face after the projection: divergent.
        let middle = [CHECK_RES / 2; 3];
        let r = measure(&desc(), |s| {
            s.velocity_mut().map_faces(|axis, at, v| if axis == 1 && at == middle { v + 0.5 } else { v })
        });
        assert!(!r.pass && r.text.contains("FAILS); (c)"), "{}", r.text);
        // A projection capped at one iteration short of a tight tolerance.
        let r = measure(&SmokeDesc { tolerance: 1e-7, max_iterations: 1, ..desc() }, |_| {});
        assert!(!r.pass && r.text.contains("FAILS); (c)"), "{}", r.text);
    }

    #[test]
    fn without_buoyancy_the_puff_does_not_rise() {
        let r = measure(&SmokeDesc { buoyancy_beta: 0.0, ..desc() }, |_| {});
        assert!(!r.pass && r.text.ends_with("FAILS)"), "{}", r.text);
    }

    #[test]
    fn a_scene_without_smoke_fails_with_a_reason() {
        let scene = crate::SceneSource::preset("homogeneous_sphere").describe(&[]).unwrap();
        let e = measure_scene(&scene).unwrap_err();
        assert!(e.contains("not a smoke simulation"), "{e}");
    }

    #[test]
    fn the_plots_show_every_step_and_the_plume_rises_frame_by_frame() {
        let scene = LESSON.scene().unwrap();
        let built = RenderScene::build(&scene, &crate::AssetSource::Embedded).unwrap();
        let p = plots(&built);
        assert_eq!(p.iter().map(|p| p.name).collect::<Vec<_>>(), ["mass", "divergence"]);
        assert_eq!(p[0].chart.series[0].points.len(), CHECK_STEPS + 1);
        assert_eq!(p[1].chart.series[0].points.len(), CHECK_STEPS);
        let t = std::time::Instant::now();
        let images = plume_frames(&built, 24, 2);
        eprintln!("three plume frames at 24 px: {:.1} s", t.elapsed().as_secs_f64());
        let light = |i: &RgbImage| i.pixels.iter().map(|p| f64::from(p.x + p.y + p.z)).sum::<f64>();
        assert_eq!(images.len(), 3);
        assert!(images.iter().all(|i| light(i) > 0.0), "each frame shows the plume");
        assert_ne!(images[0], images[2], "the plume moves");
    }
}
