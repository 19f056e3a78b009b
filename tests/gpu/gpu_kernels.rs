//! The WGSL random numbers, phase function and noise, evaluated on the GPU by the
//! kernels of shaders/kernels.wgsl, against the Rust functions they port.

use crate::common;
use glam::Vec3;
use noise::{NoiseFn, Perlin};
use volscope::density::DensityField;
use volscope::gpu::kernels::{Kernel, run_kernel};
use volscope::gpu::scene_params;
use volscope::phase::henyey_greenstein;
use volscope::rng::PixelSampler;

fn bits(v: [f32; 4]) -> [u32; 4] {
    v.map(f32::to_bits)
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn random_numbers_are_bit_identical() {
    let ctx = common::gpu();
    let mut inputs = Vec::new();
    for i in 0..4096u32 {
        let h = volscope::rng::pcg_hash(i);
        inputs.push([h, i % 97, h >> 7, [0, 1, 2, 16, 16 + i % 200][(i % 5) as usize]]);
    }
    inputs.push([u32::MAX, u32::MAX, u32::MAX, u32::MAX]);
    let scene = volscope::gpu::gpu_types::SceneParams::default();
    let out = run_kernel(&ctx, Kernel::Rng, &inputs, &[0; 256], &scene).unwrap();
    for (q, o) in inputs.iter().zip(&out) {
        let s = PixelSampler::new(q[0], q[1], q[2]).stream(q[3]);
        let expected = [s.get(0), s.get(1), s.get(7), s.get(123_456)];
        assert_eq!(o.map(f32::to_bits), expected.map(f32::to_bits), "input {q:?}");
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn every_sampler_draws_bit_identical_numbers() {
    use volscope::rng::{STREAM_CAMERA, STREAM_PIXEL, SamplerKind};
    let ctx = common::gpu();
    let scene = volscope::gpu::gpu_types::SceneParams::default();
    // Pixels over more than one mask tile, early and late frames, several seeds.
    let mut inputs = Vec::new();
    for i in 0..4096u32 {
        let (x, y) = (volscope::rng::pcg_hash(i) % 1920, i % 1080);
        let frame = [0, 1, 2, 3, 255, 256, 100_000, u32::MAX][(i % 8) as usize];
        inputs.push([y * 1920 + x, x | (y << 16), frame, i % 3]);
    }
    for kind in SamplerKind::ALL {
        let out = run_kernel(&ctx, Kernel::Sampler(kind), &inputs, &[0; 256], &scene).unwrap();
        for (q, o) in inputs.iter().zip(&out) {
            let p = PixelSampler::for_pixel(kind, (q[1] & 0xFFFF, q[1] >> 16), q[0], q[2], q[3]);
            let (cam, (u, v)) = (p.stream(STREAM_CAMERA), p.stream(STREAM_PIXEL).get_2d(0));
            let expected = [cam.get(0), cam.get(37), u, v];
            assert_eq!(o.map(f32::to_bits), expected.map(f32::to_bits), "{kind:?} input {q:?}");
        }
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn henyey_greenstein_matches_to_float_rounding() {
    let ctx = common::gpu();
    let mut inputs = Vec::new();
    for g in [-0.9999f32, -0.99, -0.5, 0.0, 0.3, 0.5, 0.99, 0.9999] {
        for i in 0..=200 {
            let c = -1.0 + i as f32 / 100.0;
            inputs.push(bits([g, c.clamp(-1.0, 1.0), 0.0, 0.0]));
        }
    }
    let out = run_kernel(&ctx, Kernel::Phase, &inputs, &[0; 256], &Default::default()).unwrap();
    let mut worst = 0.0f64;
    for (q, o) in inputs.iter().zip(&out) {
        let (g, c) = (f32::from_bits(q[0]), f32::from_bits(q[1]));
        let e = henyey_greenstein(g, c) as f64;
        let rel = (o[0] as f64 - e).abs() / e;
        worst = worst.max(rel);
        // Vulkan allows a few ulp for sqrt and division: 1e-5 is ~80 ulp.
        assert!(rel < 1e-5, "g {g} cos {c}: GPU {} CPU {e}", o[0]);
    }
    eprintln!("HG: worst relative difference {worst:.2e}");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn perlin_noise_and_fbm_match_the_noise_crate() {
    let ctx = common::gpu();
    // The noise of the Scratchapixel preset, with another seed, unbaked: the
    // scene uniforms are built the way the renderer builds them.
    let o = ["medium.density.seed=7".to_string(), "render.bake_density=0".to_string()];
    let scene = volscope::load_preset("scratchapixel_noise", &o).unwrap().built;
    let volscope::density::Density::Noise(density) = &scene.medium.density else { panic!("not noise") };
    let params = scene_params(&scene, 1, 1);
    let perm = density.permutation();
    let perlin = Perlin::new(7);
    let mut points = Vec::new();
    for i in 0..3000u32 {
        let u = |k: u32| volscope::rng::unit_f32(volscope::rng::pcg_hash(i * 3 + k)) * 2.4 - 1.2;
        points.push(Vec3::new(u(0), u(1), u(2)));
    }
    // Lattice points, zero and negative zero: the crate's corner rule for x <= 0.
    points.extend([Vec3::ZERO, Vec3::splat(-0.0), Vec3::new(1.0, -1.0, 2.0), Vec3::new(-0.4, 0.0, 0.4)]);
    let inputs: Vec<[u32; 4]> = points.iter().map(|p| bits([p.x, p.y, p.z, 0.0])).collect();
    let out = run_kernel(&ctx, Kernel::Noise, &inputs, &perm, &params).unwrap();
    let (mut worst_p, mut worst_f, mut worst_d) = (0.0f64, 0.0f64, 0.0f64);
    for (p, o) in points.iter().zip(&out) {
        let e_p = perlin.get([p.x as f64, p.y as f64, p.z as f64]);
        worst_p = worst_p.max((o[0] as f64 - e_p).abs());
        worst_f = worst_f.max((o[1] as f64 - density.fbm(*p)).abs());
        worst_d = worst_d.max((o[2] as f64 - density.density(*p) as f64).abs());
    }
    eprintln!("noise: worst |Perlin| {worst_p:.2e}, |fBm| {worst_f:.2e}, |density| {worst_d:.2e}");
    // f32 against f64: Perlin values are O(1) with O(1) gradients, so a few ulp
    // of the coordinates give ~1e-6; five octaves up to frequency 40 scale the
    // coordinate error by 40, and the density by its scale of 5.
    assert!(worst_p < 5e-6, "Perlin differs by {worst_p}");
    assert!(worst_f < 1e-4, "fBm differs by {worst_f}");
    assert!(worst_d < 5e-4, "density differs by {worst_d}");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn henyey_greenstein_samples_match_to_float_rounding() {
    // The direction sampler volpath and the marcher's environment light share.
    let ctx = common::gpu();
    let mut inputs = Vec::new();
    let mut dirs = Vec::new();
    for i in 0..2048u32 {
        let s = PixelSampler::new(i, 9, 9).stream(3);
        let d = Vec3::new(s.get(0) - 0.5, s.get(1) - 0.5, s.get(2) - 0.5).normalize();
        let d = if i % 7 == 0 {
            Vec3::Z
        } else if i % 11 == 0 {
            -Vec3::Y
        } else {
            d
        };
        let g = [-0.95f32, -0.3, 0.0, 0.0005, 0.5, 0.9][(i % 6) as usize];
        inputs.push(bits([d.x, d.y, d.z, g]));
        dirs.push((d, g));
    }
    let out = run_kernel(&ctx, Kernel::SampleHg, &inputs, &[0; 256], &Default::default()).unwrap();
    let mut worst = 0.0f32;
    for (i, ((d, g), o)) in dirs.iter().zip(&out).enumerate() {
        let s = PixelSampler::new(i as u32, 0, 0).stream(0);
        let e = volscope::phase::sample_henyey_greenstein(*d, *g, s.get(0), s.get(1));
        let err = (Vec3::new(o[0], o[1], o[2]) - e).length();
        worst = worst.max(err);
        // cos, sin and the HG inversion at a few ulp each: 1e-4 is far below any
        // difference a wrong formula makes and above Vulkan's allowed error.
        assert!(err < 1e-4, "dir {d} g {g}: GPU {o:?} CPU {e}");
    }
    eprintln!("HG sampler: worst difference {worst:.2e}");
}
