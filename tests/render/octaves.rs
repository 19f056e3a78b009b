//! The ray marcher's octaves of multiple scattering (`integrator::ray_march::octaves`):
//! one octave is today's single scattering to the bit, more octaves add light,
//! monotonically in a, and with a = b = c = 1 N octaves are N times the single
//! scattering exactly (up to f32 rounding); the octave preview of a volpath scene.

use crate::common;
use volscope::output::RgbImage;

/// A cloud preset as the ray marcher renders it, with `extra` overrides.
fn cloud(extra: &[&str]) -> volscope::RenderScene {
    let mut o =
        vec!["render.integrator=ray_march", "render.bake_density=32", "render.steps=24", "render.light_steps=8"];
    o.extend_from_slice(extra);
    common::preset("ms_cloud", &o)
}

fn mean(img: &RgbImage) -> f64 {
    img.pixels.iter().map(|p| p.as_dvec3().element_sum()).sum::<f64>() / (3 * img.pixels.len()) as f64
}

#[test]
fn one_octave_is_single_scattering_to_the_bit_whatever_the_constants() {
    let plain = common::render(cloud(&[]), 24, 18, 2);
    let one = common::render(
        cloud(&["render.octaves=1", "render.octave_a=0.3", "render.octave_b=0.2", "render.octave_c=0.1"]),
        24,
        18,
        2,
    );
    let bits = |i: &RgbImage| i.pixels.iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&plain), bits(&one));
}

#[test]
fn more_octaves_add_light_monotonically_in_a() {
    let render = |n: u32, a: f32| {
        let (n, a) = (format!("render.octaves={n}"), format!("render.octave_a={a}"));
        common::render(cloud(&[&n, &a, "render.octave_b=0.5", "render.octave_c=0.5"]), 24, 18, 1)
    };
    let single = render(1, 0.5);
    let mut last = single.clone();
    for a in [0.2, 0.5, 0.8, 1.0] {
        let img = render(3, a);
        // Each octave's term is >= 0 and grows with a^i, and the samples are
        // the same: every pixel at least the last one's (1e-6 relative: f32
        // rounding of sums in another order).
        for (p, q) in img.pixels.iter().zip(&last.pixels) {
            assert!((*p - *q).min_element() >= -1e-6 * q.max_element(), "a = {a}: {p} < {q}");
        }
        assert!(mean(&img) > mean(&last) * 1.001, "a = {a}: no light added ({} vs {})", mean(&img), mean(&last));
        last = img;
    }
}

#[test]
fn octaves_with_unit_constants_are_n_times_single_scattering() {
    // No background, so the pixel is the in-scattered radiance alone (the
    // camera's transmittance is never scaled, so the background term would not
    // scale); the environment is then dark too.
    let plain = &["background=[0.0, 0.0, 0.0]"];
    let single = common::render(cloud(plain), 20, 16, 1);
    for n in [2u32, 3, 5, 8] {
        let key = format!("render.octaves={n}");
        let o = [plain[0], &key, "render.octave_a=1", "render.octave_b=1", "render.octave_c=1"];
        let img = common::render(cloud(&o), 20, 16, 1);
        for (p, q) in img.pixels.iter().zip(&single.pixels) {
            let want = *q * n as f32;
            // f32 rounding of N additions and of products in another order.
            assert!((*p - want).abs().max_element() <= 1e-5 * want.max_element() + 1e-30, "{n}: {p} != {want}");
        }
        assert!(mean(&single) > 0.0);
    }
}

#[test]
fn octave_keys_out_of_range_are_refused_with_the_key_named() {
    let cases: &[(&str, &str)] = &[
        ("render.integrator=ray_march render.octaves=0", "render.octaves"),
        ("render.integrator=ray_march render.octaves=9", "render.octaves"),
        ("render.octaves=3", "render.octaves"), // ms_cloud is volpath
        ("render.integrator=ray_march render.octave_a=0", "render.octave_a"),
        ("render.integrator=ray_march render.octave_b=1.5", "render.octave_b"),
        ("render.integrator=ray_march render.octave_c=nan", "render.octave_c"),
    ];
    for (o, key) in cases {
        let o: Vec<String> = o.split(' ').map(String::from).collect();
        let e = volscope::load_preset("ms_cloud", &o).map(|_| ());
        let msg = format!("{:?}", e.expect_err(&format!("{o:?} accepted")));
        assert!(msg.contains(key), "{o:?}: {msg}");
    }
}

#[test]
fn the_octave_preview_of_a_volpath_scene_is_the_fitted_ray_marcher() {
    use volscope::integrator::ray_march::octaves;
    let source = volscope::SceneSource::preset("ms_cloud");
    let scene = source.describe(&[]).unwrap();
    let preview = octaves::octave_preview_of(&scene);
    let r = &preview.render;
    assert_eq!(r.integrator, volscope::scene::IntegratorKind::RayMarch);
    assert_eq!(r.octaves, octaves::FITTED_COUNT as i64);
    assert_eq!((r.octave_a, r.octave_b, r.octave_c), (octaves::DEFAULT_A, octaves::DEFAULT_B, octaves::DEFAULT_C));
    // Camera, medium, light and background are the scene's.
    assert_eq!(preview.camera, scene.camera);
    assert_eq!(preview.medium, scene.medium);
    assert_eq!(preview.light, scene.light);
    assert_eq!(preview.background, scene.background);
    // It builds, and it is brighter than the single scattering it starts from.
    let built = volscope::RenderScene::build(&preview, &source.assets()).unwrap();
    let mut single = preview.clone();
    single.render.octaves = 1;
    let single = volscope::RenderScene::build(&single, &source.assets()).unwrap();
    assert!(mean(&common::render(built, 16, 12, 1)) > mean(&common::render(single, 16, 12, 1)));
}
