//! Motion blur on the GPU against the CPU: the moving blob of
//! `tests/common/motion_blur.rs` with a 0.5-frame shutter, through the ray
//! marcher and volpath, agrees within noise (image means within 4 standard
//! errors of their difference, per-pixel RMS difference within 1.5x the
//! combined noise: the thresholds of `gpu_volpath.rs`), with different seeds so
//! that shared random numbers cannot make them agree better than their noise.
//! A GPU that ignored the shutter would fail: the same comparison against the
//! CPU's sharp render must fail it.

use crate::common;
use crate::common::accumulate;
use crate::common::motion_blur::{SIZE, constant, scene_text, write_file};
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::metrics::compare_noisy;

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_motion_blur_agrees_with_the_cpu() {
    let dir = common::temp_dir("gpu_motion_blur");
    let path = write_file(&dir, "blob.vdb", constant, false);
    for integrator in ["ray_march", "volpath"] {
        let text = scene_text(&path, integrator, "");
        let cpu = accumulate(
            Backend::Cpu,
            Arc::new(common::scene(&text, &["render.shutter=0.5", "render.seed=7"])),
            SIZE,
            SIZE,
            256,
        );
        let gpu = accumulate(Backend::Gpu, Arc::new(common::scene(&text, &["render.shutter=0.5"])), SIZE, SIZE, 256);
        let d = compare_noisy(&gpu, &cpu);
        if d.z.abs() >= 4.0 || d.rmse_ratio() >= 1.5 {
            let dir = common::write_failure_images(&format!("gpu-motion-blur-{integrator}"), &gpu.mean(), &cpu.mean());
            panic!("{integrator}: {d:?} (rmse ratio {:.3}); images in {}", d.rmse_ratio(), dir.display());
        }
        // Power: the sharp blob is told apart by the same comparison.
        let sharp = accumulate(Backend::Cpu, Arc::new(common::scene(&text, &["render.seed=7"])), SIZE, SIZE, 256);
        let s = compare_noisy(&gpu, &sharp);
        assert!(s.rmse_ratio() >= 1.5, "{integrator}: the blurred GPU image is within noise of the sharp one: {s:?}");
        eprintln!("{integrator}: z {:.2}, rmse ratio {:.3} (sharp: {:.1})", d.z, d.rmse_ratio(), s.rmse_ratio());
    }
}
