//! A turned OpenVDB density (`medium.density.transform.rotate`, `up = "z"`)
//! renders on the GPU as on the CPU: the WGSL lookup takes the same
//! world-to-index matrix (`SparseParams::index_row_x/_y/_z`) as `SparseGrid`.

use crate::common;
use crate::common::orders::max_rel_diff as max_rel;
use std::sync::Arc;
use volscope::backend::Backend;

/// No jitter and the independent sampler: one frame is a deterministic march.
const DETERMINISTIC: [&str; 3] = ["render.jitter=false", "render.pixel_jitter=false", "render.sampler=\"independent\""];

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn a_turned_vdb_plume_renders_the_same_on_the_gpu() {
    // Deterministic march (no jitter), as the unturned plume's GPU test: the
    // backends differ by float rounding only (the GPU's fused multiply-adds in
    // the matrix and over 96 steps, the blackbody table), 1e-4 relative.
    for turn in ["medium.density.transform.rotate=[30, 20, -10]", "medium.density.up=\"z\""] {
        let s = || common::preset("vdb_plume", &[DETERMINISTIC.as_slice(), &[turn]].concat());
        let cpu = common::render_on(Backend::Cpu, Arc::new(s()), 40, 40, 1);
        let plain = common::render_on(Backend::Cpu, Arc::new(common::preset("vdb_plume", &DETERMINISTIC)), 40, 40, 1);
        assert!(cpu.pixels.iter().any(|p| p.x > p.z * 1.5 && p.x > 0.02), "{turn}: the plume glows somewhere");
        assert!(max_rel(&cpu, &plain, 1e-2) > 0.1, "{turn}: the turn changes the image");
        let gpu = common::render_on(Backend::Gpu, Arc::new(s()), 40, 40, 1);
        let e = max_rel(&gpu, &cpu, 1e-2);
        if e > 1e-4 {
            let dir = common::write_failure_images("vdb-rotate-gpu", &gpu, &cpu);
            panic!("{turn}: GPU vs CPU {e}; images in {}", dir.display());
        }
    }
}
