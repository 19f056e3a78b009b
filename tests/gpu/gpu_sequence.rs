//! An OpenVDB sequence played through the GPU backend as the viewer plays it:
//! one renderer, the scene changed frame by frame (`set_scene` uploads the new
//! frame's density, majorant and light bake), each frame's image agreeing with
//! the CPU's within the limits of `gpu_render` (same random numbers, f32
//! rounding only). The upload time per frame is printed.

use crate::common;
use std::sync::Arc;
use volscope::backend::{self, Backend, ImageSize};
use volscope::scene::load::parse_scene;
use volscope::{AssetSource, RenderScene};

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_sequence_plays_through_the_gpu_backend_frame_by_frame() {
    let assets = AssetSource::Dir(std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sequence"));
    let text = "[volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[render]\nsteps = 24\nbake_light = 32\n\
                [medium]\nsigma_a = 0.5\nsigma_s = 2.0\n[medium.density]\nkind = \"vdb\"\npath = \"blob_####.vdb\"\n\
                [medium.emission]\nkind = \"blackbody\"\ngrid = \"temperature\"\nintensity = 0.02\n";
    let base = parse_scene(text, "gpu sequence").unwrap();
    let frame = |f: i64| {
        let mut s = base.clone();
        s.animation.frame = Some(f);
        Arc::new(RenderScene::build(&s, &assets).unwrap())
    };
    let ctx = common::gpu();
    let (w, h) = (40, 40);
    let mut gpu = backend::open(Backend::Gpu, Some(&ctx), frame(1), ImageSize::new(w, h)).unwrap();
    let mut previous: Option<volscope::output::RgbImage> = None;
    for f in 1..=4 {
        let scene = frame(f);
        let start = std::time::Instant::now();
        gpu.set_scene(scene.clone()).unwrap();
        let upload_ms = start.elapsed().as_secs_f64() * 1e3;
        backend::render_frames(gpu.as_mut(), 2, |_| {}).unwrap();
        let image = gpu.mean().unwrap();
        let cpu = common::render_on(Backend::Cpu, scene, w, h, 2);
        eprintln!("frame {f}: set_scene (upload) {upload_ms:.2} ms");
        crate::gpu_render::assert_agree(&format!("sequence frame {f}"), &image, &cpu);
        if let Some(p) = &previous {
            let diff: f32 = p.pixels.iter().zip(&image.pixels).map(|(a, b)| (*a - *b).abs().element_sum()).sum();
            assert!(diff > 1e-3, "frame {f} shows a new density: the image changed by {diff}");
        }
        previous = Some(image);
    }
}
