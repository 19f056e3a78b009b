//! `volscope render --backend gpu` and `volscope bench --backend gpu` end to end,
//! and the clear refusal when there is no adapter.

use crate::common;
use crate::common::volscope_env as volscope;

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_render_writes_the_cpu_image() {
    common::gpu();
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gpu-cli");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let (gpu, cpu) = (d.join("gpu.exr"), d.join("cpu.exr"));
    for (backend, out) in [("gpu", &gpu), ("cpu", &cpu)] {
        let o = volscope(
            &[
                "render",
                "--preset",
                "scratchapixel_noise",
                "--width",
                "24",
                "--height",
                "16",
                "--spp",
                "3",
                "-q",
                "--backend",
                backend,
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{backend}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let a = image::open(&gpu).unwrap().into_rgb32f();
    let b = image::open(&cpu).unwrap().into_rgb32f();
    let max =
        a.pixels().zip(b.pixels()).flat_map(|(p, q)| (0..3).map(move |i| (p.0[i] - q.0[i]).abs())).fold(0.0, f32::max);
    // Same samples on both backends: f32 rounding only (see tests/gpu/gpu_render.rs).
    assert!(max < 1e-4, "GPU and CPU files differ by {max}");
}

#[test]
fn no_adapter_is_a_clear_error_not_a_panic() {
    // No Metal on Linux: wgpu finds no adapter at all.
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gpu-cli-none");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("never.png");
    let _ = std::fs::remove_file(&out);
    let o = volscope(
        &[
            "render",
            "--preset",
            "homogeneous_sphere",
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--backend",
            "gpu",
            "--out",
            out.to_str().unwrap(),
        ],
        &[("WGPU_BACKEND", "metal")],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "should fail: {err}");
    assert!(err.contains("no GPU adapter found"), "{err}");
    assert!(err.contains("--backend cpu"), "the message names the way out: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "nothing is written");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_bench_prints_its_table() {
    common::gpu();
    let o = volscope(
        &[
            "bench",
            "--backend",
            "gpu",
            "--preset",
            "homogeneous_sphere",
            "--width",
            "32",
            "--height",
            "32",
            "--frames",
            "2",
            "--goal",
        ],
        &[],
    );
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(s.contains("| homogeneous_sphere | 32x32 |"), "{s}");
    assert!(s.contains("render.light_steps=32"), "the goal rows are there: {s}");
}
