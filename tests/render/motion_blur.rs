//! Motion blur from a velocity grid (`render.shutter`): a blob moving at a
//! constant velocity renders as its analytic streak, the box-filtered average
//! of the blob moved across the shutter; shutter 0 is the render without
//! motion to the bit; a staggered and a cell-centred velocity of the same field
//! blur alike; the widened majorant bounds the moved density.
//!
//! The files are written in the test with volscope's own writer
//! (`tests/common/motion_blur.rs`).

use crate::common;
use crate::common::motion_blur::{
    FPS, SHUTTER, SIZE, SPEED, constant, linear, scene_text, write_file, write_file_active_above,
};
use glam::Vec3;
use std::sync::Arc;
use volscope::RenderScene;
use volscope::accumulator::Accumulator;
use volscope::backend::Backend;
use volscope::density::DensityField;
use volscope::medium::motion::Moved;

fn build(text: &str, overrides: &[&str]) -> RenderScene {
    common::scene(text, overrides)
}

fn accumulate(scene: RenderScene, frames: u32) -> Accumulator {
    common::accumulate(Backend::Cpu, Arc::new(scene), SIZE, SIZE, frames)
}

#[test]
fn a_moving_blob_renders_as_its_box_filtered_streak() {
    let dir = common::temp_dir("motion_blur_streak");
    let path = write_file(&dir, "blob.vdb", constant, false);
    let text = scene_text(&path, "ray_march", "");
    let shutter = format!("render.shutter={SHUTTER}");
    let blurred = accumulate(build(&text, &[&shutter]), 512);
    // The reference: the blob moved to K positions evenly across the shutter
    // (midpoints of K equal parts), rendered without motion, averaged. The
    // midpoint rule's error is below (dx)^2 / 24 * max|f''| with dx = 0.5 / K:
    // 1e-4 at K = 48 for this blob's curvature; it is in the threshold.
    const K: usize = 48;
    let mut reference = vec![Vec3::ZERO; (SIZE * SIZE) as usize];
    for k in 0..K {
        let t_secs = ((k as f32 + 0.5) / K as f32 - 0.5) * SHUTTER / FPS;
        let dx = SPEED * t_secs;
        let moved = scene_text(&path, "ray_march", &format!(", transform = {{ translate = [{dx}, 0, 0] }}"));
        let img = accumulate(build(&moved, &[]), 1).mean();
        for (r, p) in reference.iter_mut().zip(&img.pixels) {
            *r += *p / K as f32;
        }
    }
    let mean = blurred.mean();
    let se = blurred.std_error();
    let sharp = accumulate(build(&text, &[]), 1).mean();
    // 5 standard errors per pixel (1600 pixels: a false alarm of about 1e-3 for
    // normal errors) plus the midpoint rule's 1e-4.
    let (mut worst, mut streak_pixels) = (0.0f32, 0);
    for (i, reference) in reference.iter().enumerate() {
        let (m, r, s) = (mean.pixels[i].x, reference.x, se.pixels[i].x);
        let z = (m - r).abs() - 5.0 * s - 1e-4;
        worst = worst.max(z);
        assert!(z <= 0.0, "pixel {i}: blurred {m} vs streak {r}, standard error {s}");
        // Power: where the streak differs from the sharp blob by far more than
        // the noise, a render without blur would fail the test.
        if (sharp.pixels[i].x - r).abs() > 10.0 * s + 1e-3 {
            streak_pixels += 1;
        }
    }
    assert!(streak_pixels > 40, "only {streak_pixels} pixels tell the streak from the sharp blob");
    eprintln!("streak: worst excess {worst}, {streak_pixels} pixels differ from the sharp blob");
}

#[test]
fn shutter_0_is_the_render_without_motion_to_the_bit() {
    let dir = common::temp_dir("motion_blur_zero");
    let path = write_file(&dir, "blob.vdb", constant, false);
    for integrator in ["ray_march", "volpath"] {
        let text = scene_text(&path, integrator, "");
        let zero = build(&text, &["render.shutter=0"]);
        assert!(zero.medium.motion.is_none());
        let a = accumulate(zero, 4).mean();
        let b = accumulate(build(&text, &[]), 4).mean();
        let bits = |img: &volscope::output::RgbImage| {
            img.pixels.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b), "{integrator}");
        let blurred = accumulate(build(&text, &["render.shutter=0.5"]), 4).mean();
        assert_ne!(bits(&a), bits(&blurred), "{integrator}: the shutter must change the image");
    }
}

#[test]
fn staggered_and_cell_centred_velocity_blur_alike() {
    let dir = common::temp_dir("motion_blur_staggered");
    let centred = write_file(&dir, "centred.vdb", linear, false);
    let staggered = write_file(&dir, "staggered.vdb", linear, true);
    let s = ["render.shutter=0.5"];
    for integrator in ["ray_march", "volpath"] {
        let a = build(&scene_text(&centred, integrator, ""), &s);
        let b = build(&scene_text(&staggered, integrator, ""), &s);
        // The two fields agree at every point of the volume (trilinear blends
        // of a linear field are exact) up to f32 rounding.
        let (va, vb) = (&a.medium.motion.as_ref().unwrap().velocity, &b.medium.motion.as_ref().unwrap().velocity);
        assert!(vb.staggered() && !va.staggered());
        for k in 0..200 {
            let p = Vec3::new(hash(k, 1), hash(k, 2), hash(k, 3)) * 2.0 - 1.0;
            let (x, y) = (va.at(p), vb.at(p));
            assert!((x - y).abs().max_element() < 1e-4 * SPEED, "{p}: {x} vs {y}");
            assert!((x - linear(p)).abs().max_element() < 1e-4 * SPEED, "{p}: {x} vs {}", linear(p));
        }
        let (ia, ib) = (accumulate(a, 8).mean(), accumulate(b, 8).mean());
        // The same seed: the same times; the images differ by the rounding.
        let d = ia.pixels.iter().zip(&ib.pixels).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f32::max);
        assert!(d < 1e-4, "{integrator}: staggered and cell-centred differ by {d}");
    }
}

/// A hash in [0, 1) of (k, salt).
fn hash(k: u32, salt: u32) -> f32 {
    volscope::rng::unit_f32(volscope::rng::pcg_hash(k.wrapping_mul(0x9E37_79B9) ^ volscope::rng::pcg_hash(salt)))
}

#[test]
fn the_widened_majorant_bounds_the_moved_density_along_random_rays() {
    let dir = common::temp_dir("motion_blur_majorant");
    let path = write_file(&dir, "blob.vdb", constant, false);
    let text = scene_text(&path, "volpath", "");
    let scene = build(&text, &["render.shutter=1", "render.majorant_res=48"]);
    let still = build(&text, &["render.majorant_res=48"]);
    let motion = scene.medium.motion.as_ref().unwrap();
    let (volscope::medium::Majorant::Grid(widened), volscope::medium::Majorant::Grid(narrow)) =
        (&scene.medium.majorant, &still.medium.majorant)
    else {
        panic!("a vdb density has a majorant grid");
    };
    let volscope::density::Density::Sparse(grid) = &scene.medium.density else { panic!("a vdb density is sparse") };
    let (mut checked, mut above_narrow) = (0, 0);
    for k in 0..2000 {
        // A random ray through the box, a random point on it, a random time.
        let o = Vec3::new(hash(k, 4), hash(k, 5), hash(k, 6)) * 2.0 - 1.0;
        let dir = (Vec3::new(hash(k, 7), hash(k, 8), hash(k, 9)) * 2.0 - 1.0).normalize_or(Vec3::X);
        let dt_secs = (hash(k, 10) - 0.5) * motion.shutter_secs;
        let moved = Moved { density: grid.as_ref(), velocity: &motion.velocity, dt_secs };
        for j in 0..64 {
            let p = o + dir * (j as f32 / 64.0 * 2.0);
            if p.abs().max_element() > 1.0 {
                continue;
            }
            let d = moved.density(p);
            checked += 1;
            assert!(d <= widened.majorant_at(p), "{p} at {dt_secs} s: density {d} above {}", widened.majorant_at(p));
            above_narrow += (d > narrow.majorant_at(p)) as u32;
        }
    }
    // Power: the unwidened grid is exceeded somewhere, so the widening matters.
    assert!(checked > 10_000 && above_narrow > 0, "{checked} points, {above_narrow} above the still majorant");
}

#[test]
fn bad_shutters_and_files_without_velocity_are_refused_naming_the_key() {
    use volscope::scene::load::parse_scene_with_overrides;
    let dir = common::temp_dir("motion_blur_refusals");
    let path = write_file(&dir, "blob.vdb", constant, false);
    let build_err = |text: &str, o: &str| {
        let s = parse_scene_with_overrides(text, "test", &[o.to_string()]).unwrap();
        RenderScene::build(&s, &volscope::AssetSource::Dir(dir.clone())).err().map(|e| e.to_string())
    };
    let text = scene_text(&path, "ray_march", "");
    for bad in ["nan", "-0.1", "1.5", "inf"] {
        let e = build_err(&text, &format!("render.shutter={bad}")).unwrap_or_else(|| panic!("{bad} accepted"));
        assert!(e.contains("render.shutter"), "{bad}: {e}");
    }
    // A file with no vector grid: refused, naming the key and the grids it has.
    let no_velocity = dir.join("density_only.vdb");
    let f = volscope::vdb::VdbFile::open(&path).unwrap();
    let g = f.read_grid("density").unwrap();
    let grid = volscope::vdb::write::GridToWrite::fog_volume("density", g.transform, g.tree);
    volscope::vdb::write::write_vdb(&no_velocity, &[grid], Default::default()).unwrap();
    let e = build_err(&scene_text(&no_velocity, "volpath", ""), "render.shutter=0.5").unwrap();
    assert!(e.contains("render.shutter") && e.contains("\"density\""), "{e}");
    // A density that is not a vdb has no velocity to read.
    let e = build_err("[render]\nshutter = 0.5\n", "render.seed=1").unwrap();
    assert!(e.contains("render.shutter"), "{e}");
    // The same file at shutter 0 builds, reading no velocity.
    assert!(build_err(&scene_text(&no_velocity, "volpath", ""), "render.shutter=0").is_none());
}

#[test]
fn the_probe_reads_the_speed_along_the_ray_without_a_shutter_and_only_when_asked() {
    let dir = common::temp_dir("motion_blur_probe");
    let path = write_file(&dir, "shear.vdb", linear, true);
    let scene = build(&scene_text(&path, "ray_march", ""), &["render.shutter=0"]);
    assert!(scene.medium.motion.is_none());
    let velocity = scene.velocity.as_ref().expect("a vdb density has a lazy velocity");
    assert!(!velocity.is_read(), "a build at shutter 0 reads no velocity");
    let (x, y) = (SIZE / 2, SIZE / 2);
    let p = volscope::probe::probe_pixel(&scene, x, y, SIZE, SIZE).expect("the centre ray hits the volume");
    assert!(velocity.is_read(), "the probe read it");
    let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, SIZE, SIZE);
    // The field is linear, so its trilinear reading is exact wherever the
    // staggered faces are read right: f32 rounding only (speeds up to ~3 * SPEED).
    let mut checked = 0;
    for c in &p.curve {
        let at = ray.at(c.t);
        if at.abs().max_element() > 0.9 {
            continue; // near the box's faces the density's default volume ends
        }
        let want = linear(at).dot(ray.dir);
        let got = c.speed_along_ray.expect("the file has a velocity grid");
        assert!((got - want).abs() < 1e-3 * SPEED, "t {}: {got} vs {want}", c.t);
        checked += 1;
    }
    assert!(checked > 100, "{checked} points checked");

    // A file without a vector grid: no speed, and nothing refused.
    let only = dir.join("density_only.vdb");
    let f = volscope::vdb::VdbFile::open(&path).unwrap();
    let g = f.read_grid("density").unwrap();
    let grid = volscope::vdb::write::GridToWrite::fog_volume("density", g.transform, g.tree);
    volscope::vdb::write::write_vdb(&only, &[grid], Default::default()).unwrap();
    let scene = build(&scene_text(&only, "volpath", ""), &[]);
    let p = volscope::probe::probe_pixel(&scene, x, y, SIZE, SIZE).unwrap();
    assert!(p.curve.iter().all(|c| c.speed_along_ray.is_none()));
}

#[test]
fn the_default_volume_grows_by_the_shutters_reach_so_the_streak_is_not_cut() {
    let dir = common::temp_dir("motion_blur_reach");
    // Active only where the blob is above 1e-3 (radius ~0.45): the grid's own
    // box, the default volume, hugs it, while the shutter moves it +-0.25.
    let path = write_file_active_above(&dir, "tight.vdb", constant, false, Some(1e-3));
    let boxed = scene_text(&path, "ray_march", "");
    let unboxed = boxed.replace("[volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n", "");
    assert_ne!(boxed, unboxed);
    let sharp = build(&unboxed, &[]);
    let (lo, hi) = sharp.shape.bounds();
    assert!(hi.x < 0.6, "the grid's box hugs the blob: {lo} {hi}");
    // A fine fixed step, so that the two volumes' different chords march to
    // the same integral (midpoint rule error well below 5e-4 at h = 0.004
    // for a Gaussian of sigma 0.12); the times are the same random numbers in
    // both (no other jitter), so only the quadrature differs.
    let o = [format!("render.shutter={SHUTTER}"), "render.step_length=0.004".to_owned()];
    let o: Vec<&str> = o.iter().map(String::as_str).collect();
    let default_volume = build(&unboxed, &o);
    let (dlo, dhi) = default_volume.shape.bounds();
    let reach = SPEED * SHUTTER / FPS / 2.0;
    assert!((dhi.x - hi.x - reach).abs() < 1e-3 && (lo.x - dlo.x - reach).abs() < 1e-3, "{dlo} {dhi}");
    let frames = 48;
    let got = accumulate(default_volume, frames).mean();
    let want = accumulate(build(&boxed, &o), frames).mean();
    let worst = got.pixels.iter().zip(&want.pixels).map(|(a, b)| (*a - *b).abs().max_element()).fold(0.0, f32::max);
    // Measured 1.3e-5: the midpoint rule's error, with room.
    assert!(worst < 5e-4, "the default volume's blur differs from the whole box's by {worst}");
    // Power: the volume clipped at the grid's box (what it was before) cuts
    // the streak by several times that (measured 0.023).
    let clipped = format!("{unboxed}[volume]\nshape = \"box\"\nmin = {:?}\nmax = {:?}\n", lo.to_array(), hi.to_array());
    let cut = accumulate(build(&clipped, &o), frames).mean();
    let cut_worst = cut.pixels.iter().zip(&want.pixels).map(|(a, b)| (*a - *b).abs().max_element()).fold(0.0, f32::max);
    assert!(cut_worst > 10.0 * 5e-4, "clipping at the grid's box changes only {cut_worst}");
    eprintln!("reach: default volume within {worst} of the whole box; clipped at the grid's box: {cut_worst}");
}

#[test]
fn the_velocity_scale_multiplies_the_motion_and_bad_scales_are_refused() {
    let dir = common::temp_dir("motion_blur_scale");
    let path = write_file(&dir, "blob.vdb", constant, false);
    let text = scene_text(&path, "ray_march", "");
    // Twice the unit over half the shutter moves every lookup as far.
    let a = accumulate(build(&text, &["render.shutter=0.5"]), 16).mean();
    let b = accumulate(build(&text, &["render.shutter=0.25", "render.velocity_scale=2"]), 16).mean();
    let worst = a.pixels.iter().zip(&b.pixels).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f32::max);
    // The same times (the same random numbers); only f32 rounding differs.
    assert!(worst < 1e-4, "{worst}");
    let c = accumulate(build(&text, &["render.shutter=0.25"]), 16).mean();
    let apart = a.pixels.iter().zip(&c.pixels).map(|(x, y)| (*x - *y).abs().max_element()).fold(0.0, f32::max);
    assert!(apart > 0.01, "half the shutter at the same unit must differ: {apart}");
    // The probe's speed follows the unit too.
    let s = build(&text, &["render.velocity_scale=0.5"]);
    let v = s.velocity.as_ref().unwrap().get().unwrap().at(Vec3::ZERO);
    assert!((v - Vec3::new(0.5 * SPEED, 0.0, 0.0)).abs().max_element() < 1e-3, "{v}");
    for bad in ["nan", "0", "-1", "inf", "1e12"] {
        let scene =
            volscope::scene::load::parse_scene_with_overrides(&text, "test", &[format!("render.velocity_scale={bad}")])
                .unwrap();
        let e = RenderScene::build(&scene, &volscope::AssetSource::Dir(dir.clone())).err().map(|e| e.to_string());
        assert!(e.as_deref().is_some_and(|e| e.contains("render.velocity_scale")), "{bad}: {e:?}");
    }
}
