//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;
use volscope::output::{RgbImage, save_image};
use volscope::scene::Tonemap;
use volscope::scene::load::parse_scene_with_overrides;
use volscope::{AssetSource, RenderScene};

/// Builds a scene from TOML text plus overrides (grids relative to the temp dir).
pub fn scene(text: &str, overrides: &[&str]) -> RenderScene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = parse_scene_with_overrides(text, "test", &o).unwrap();
    RenderScene::build(&s, &AssetSource::Dir(std::env::temp_dir())).unwrap()
}

/// Builds an embedded preset with overrides.
pub fn preset(name: &str, overrides: &[&str]) -> RenderScene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    volscope::load_preset(name, &o).unwrap().1
}

/// A preset's scene description with small bakes (32-cell density, 16-cell light),
/// which keep the many renders of the extremes tests quick.
pub fn preset_with_small_bakes(name: &str) -> volscope::scene::Scene {
    let text = volscope::presets::preset_text(name).unwrap();
    let o = ["render.bake_density=32".to_string(), "render.bake_light=16".to_string()];
    parse_scene_with_overrides(text, name, &o).unwrap()
}

/// Renders `frames` frames.
pub fn render(scene: RenderScene, w: u32, h: u32, frames: u32) -> RgbImage {
    volscope::renderer::render_image(Arc::new(scene), w, h, frames)
}

/// Where failing tests leave their images.
pub fn output_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("test-output");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `actual`, `expected` and a 10x amplified |difference| as EXR and PNG
/// under [`output_dir`] and returns the folder, for failure messages.
pub fn write_failure_images(name: &str, actual: &RgbImage, expected: &RgbImage) -> PathBuf {
    let dir = output_dir();
    let diff = RgbImage {
        width: actual.width,
        height: actual.height,
        pixels: actual.pixels.iter().zip(&expected.pixels).map(|(a, b)| (*a - *b).abs() * 10.0).collect(),
    };
    for (suffix, img) in [("actual", actual), ("expected", expected), ("diff_x10", &diff)] {
        for ext in ["exr", "png"] {
            let _ = save_image(img, &dir.join(format!("{name}-{suffix}.{ext}")), 0.0, Tonemap::Clamp, true);
        }
    }
    dir
}

/// A headless GPU context, or `None` (with the reason printed) when this machine
/// has no adapter. With `VOLSCOPE_REQUIRE_GPU=1` (as CI sets) a missing adapter
/// fails the test instead.
pub fn gpu() -> Option<volscope::gpu::GpuContext> {
    use std::sync::OnceLock;
    static CTX: OnceLock<Result<volscope::gpu::GpuContext, String>> = OnceLock::new();
    match CTX.get_or_init(|| volscope::gpu::GpuContext::new_headless().map_err(|e| e.to_string())) {
        Ok(c) => Some(c.clone()),
        Err(e) => {
            if std::env::var("VOLSCOPE_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("VOLSCOPE_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            eprintln!("skipping GPU test: {e} (install mesa-vulkan-drivers for lavapipe)");
            None
        }
    }
}
