//! The smoke solver's step time (`volscope bench --smoke`): milliseconds per
//! step at a resolution, part by part, and the divergence the projection reached.
//!
//! How it works: the default smoke scene (sphere emitter, open top, MacCormack)
//! at `res^3` cells in the box [-1, 1]^3 runs `warmup_steps` untimed steps, so a
//! plume has risen and the pressure solve has real work (an empty box projects in
//! no iterations), then `steps` timed steps. Each figure is the median over the
//! timed steps; the divergence is the largest any timed step left.

use super::median;
use crate::error::SceneError;
use crate::scene::SmokeDesc;
use crate::smoke::Smoke;
use glam::Vec3;

/// One resolution's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct SmokeBench {
    /// Cells per axis.
    pub res: u32,
    /// Timed steps.
    pub steps: u32,
    /// Median whole step, ms.
    pub step_ms: f64,
    /// Median emit + advection, ms.
    pub advect_ms: f64,
    /// Median dissipation + forces + walls, ms.
    pub forces_ms: f64,
    /// Median projection, ms.
    pub project_ms: f64,
    /// Median PCG iterations.
    pub iterations: f64,
    /// Largest relative divergence after projection over the timed steps.
    pub max_divergence: f32,
    /// The solver's buffers, bytes.
    pub bytes: usize,
}

/// Times the solver at `res^3` (see the module doc).
pub fn bench_smoke(res: u32, warmup_steps: u32, steps: u32) -> Result<SmokeBench, SceneError> {
    let desc = SmokeDesc { resolution: [res; 3], ..SmokeDesc::default() };
    let mut s = Smoke::new(&desc, Vec3::splat(-1.0), Vec3::splat(1.0))?;
    for _ in 0..warmup_steps {
        s.step();
    }
    let (mut total, mut adv, mut forces, mut proj, mut iters) = (vec![], vec![], vec![], vec![], vec![]);
    let mut max_divergence = 0f32;
    for _ in 0..steps {
        let st = s.step();
        total.push(st.total_ms());
        adv.push(st.advect_ms);
        forces.push(st.forces_ms);
        proj.push(st.project_ms);
        iters.push(f64::from(st.projection.iterations));
        max_divergence = max_divergence.max(st.projection.relative_divergence);
    }
    Ok(SmokeBench {
        res,
        steps,
        step_ms: median(&mut total),
        advect_ms: median(&mut adv),
        forces_ms: median(&mut forces),
        project_ms: median(&mut proj),
        iterations: median(&mut iters),
        max_divergence,
        bytes: s.bytes(),
    })
}

/// The markdown table of `rows` (header, separator, one line each).
pub fn smoke_table(rows: &[SmokeBench]) -> String {
    let mut out = String::from(
        "| grid | timed steps | ms/step | advect ms | forces ms | project ms | PCG iterations | max rel. divergence | MiB |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        out += &format!(
            "| {0}^3 | {1} | {2:.1} | {3:.1} | {4:.1} | {5:.1} | {6} | {7:.1e} | {8:.0} |\n",
            r.res,
            r.steps,
            r.step_ms,
            r.advect_ms,
            r.forces_ms,
            r.project_ms,
            r.iterations,
            r.max_divergence,
            r.bytes as f64 / (1 << 20) as f64
        );
    }
    out
}
