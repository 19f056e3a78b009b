//! The samplers (`render.sampler`) on whole images: every sampler converges to
//! the same image, and empty-space skipping (`render.skip_empty`) changes the
//! cost only.
//!
//! "Within noise" is [`volscope::metrics::compare_noisy`] against the
//! independent sampler at another seed: image means within 4 combined standard
//! errors and per-pixel RMSE at most 1.5x the combined noise. The stratified
//! samplers' standard errors are computed as if their frames were independent,
//! which overstates their noise, so the RMSE bound is loose for them; the mean's
//! z, over thousands of pixels and 256 frames, still catches a bias of a small
//! fraction of a percent.

use crate::common;
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::metrics::compare_noisy;
use volscope::rng::SamplerKind;

fn accumulate(name: &str, overrides: &[&str], size: u32, frames: u32) -> volscope::accumulator::Accumulator {
    common::accumulate(Backend::Cpu, Arc::new(common::preset(name, overrides)), size, size, frames)
}

#[test]
fn every_sampler_converges_to_the_independent_image() {
    for (name, extra) in [
        ("homogeneous_sphere", vec![]),
        ("baked_cloud", vec![]),
        ("backlit_anisotropic", vec!["render.bake_density=32", "render.bake_light=32"]),
        ("homogeneous_sphere", vec!["render.integrator=volpath", "render.max_bounces=8"]),
    ] {
        let with = |sampler: SamplerKind, seed: u32| {
            let mut o = extra.clone();
            let s = format!("render.sampler={}", sampler.name());
            let seed = format!("render.seed={seed}");
            o.push(&s);
            o.push(&seed);
            accumulate(name, &o, 24, 256)
        };
        let independent = with(SamplerKind::Independent, 11);
        for sampler in [SamplerKind::Sobol, SamplerKind::BlueNoise] {
            let other = with(sampler, 12);
            let d = compare_noisy(&independent, &other);
            let label = format!("{name} {extra:?} {sampler:?}");
            if d.z.abs() >= 4.0 || d.rmse_ratio() >= 1.5 {
                let dir = common::write_failure_images(
                    &label.replace([' ', '"', '[', ']', ','], "_"),
                    &other.mean(),
                    &independent.mean(),
                );
                panic!("{label}: {d:?} (rmse ratio {:.3}); images in {}", d.rmse_ratio(), dir.display());
            }
            eprintln!("{label}: z {:.2}, rmse ratio {:.3}", d.z, d.rmse_ratio());
        }
    }
}

#[test]
fn a_stratified_sampler_has_less_error_than_independent_at_equal_frames() {
    // Against a long sobol reference: the point of the samplers. The sphere's
    // error at 64 frames is mostly pixel-position and step-offset noise.
    let reference = accumulate("homogeneous_sphere", &["render.sampler=sobol", "render.seed=99"], 24, 2048).mean();
    let error = |sampler: &str| {
        let s = format!("render.sampler={sampler}");
        let img = accumulate("homogeneous_sphere", &[&s, "render.seed=5"], 24, 64).mean();
        volscope::metrics::compare(&img, &reference).rmse
    };
    let (independent, sobol, blue) = (error("independent"), error("sobol"), error("blue_noise"));
    eprintln!("RMSE at 64 frames: independent {independent:.3e}, sobol {sobol:.3e}, blue noise {blue:.3e}");
    assert!(sobol < 0.5 * independent, "sobol {sobol} vs independent {independent}");
    assert!(blue < 0.7 * independent, "blue noise {blue} vs independent {independent}");
}

#[test]
fn skipping_empty_space_leaves_every_image_bit_identical() {
    // baked_cloud has the empty cells (55 % of its subsegments lie in them); a
    // cloud whose grid is nearly full is not walked at all.
    let dense = common::preset("dense_cloud", &[]);
    assert!(!volscope::integrator::KernelFeatures::for_scene(&dense, Default::default()).skip_empty);
    for name in ["baked_cloud"] {
        for extra in [
            &[][..],
            &["render.march=backward"][..],
            &["render.termination=roulette", "render.roulette_threshold=0.3"][..],
            &["render.bake_light=0", "render.light_steps=4", "render.bake_density=32"][..],
        ] {
            let mut on = extra.to_vec();
            on.push("render.skip_empty=true");
            let mut off = extra.to_vec();
            off.push("render.skip_empty=false");
            let scene_on = common::preset(name, &on);
            assert!(
                volscope::integrator::KernelFeatures::for_scene(&scene_on, Default::default()).skip_empty,
                "{name} {extra:?}: skip_empty should be in effect"
            );
            let a = common::render(scene_on, 32, 24, 2);
            let b = common::render(common::preset(name, &off), 32, 24, 2);
            assert!(a.pixels == b.pixels, "{name} {extra:?}: skip_empty changed the image");
        }
    }
}

#[test]
fn a_sampler_name_that_does_not_exist_is_refused_with_the_key_named() {
    let err = volscope::load_preset("homogeneous_sphere", &["render.sampler=halton".to_string()]).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("sampler") && msg.contains("halton"), "{msg}");
}
