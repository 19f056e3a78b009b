//! The study's time to error and its new groups: the sampler rows and the
//! skip-empty pair are where the sweep puts them, the skip-empty pair renders
//! the same image at both settings (so equal errors, checkpoint by checkpoint),
//! and the CSV carries each row's time to 1 % and 0.1 %, slope and curve.

use crate::common;
use volscope::rng::SamplerKind;
use volscope::study::{self, Group, StudyOptions};

/// A study at 8x8 with no time budget: every fixed-time run stops at
/// [`study::MIN_CURVE_FRAMES`] frames, so the rows are deterministic.
fn options() -> StudyOptions {
    StudyOptions {
        width: 8,
        height: 8,
        frames: 2,
        budget_secs: 0.0,
        reference_frames: 4,
        reference_steps: 128,
        reference_light_steps: 16,
        ..StudyOptions::new(true)
    }
}

#[test]
fn the_sampler_and_skip_empty_groups_sit_between_the_marcher_and_volpath() {
    let all = Group::ALL;
    let at = |g: Group| all.iter().position(|x| *x == g).unwrap();
    assert!(at(Group::Bake) < at(Group::Sampler) && at(Group::Sampler) < at(Group::SkipEmpty));
    assert!(at(Group::SkipEmpty) < at(Group::Volpath));
    assert!(!Group::Sampler.is_volpath() && !Group::SkipEmpty.is_volpath());
    assert_eq!((Group::Sampler.name(), Group::SkipEmpty.name()), ("sampler", "skip empty"));

    let cloud = study::configs(&common::preset_with_small_bakes("scratchapixel_noise"), true);
    let samplers: Vec<_> = cloud.iter().filter(|c| c.group == Group::Sampler).collect();
    let labels: Vec<&str> = samplers.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["sampler independent", "sampler sobol", "sampler blue_noise"]);
    for (c, k) in samplers.iter().zip(SamplerKind::ALL) {
        let want = format!("render.sampler={}", k.name());
        assert!(c.overrides.contains(&want) && c.overrides.iter().any(|o| o == "render.integrator=ray_march"), "{c:?}");
        // The scene's own settings otherwise: nothing but the sampler and the integrator.
        assert_eq!(c.overrides.len(), 2, "{c:?}");
    }
    let skip: Vec<&str> = cloud.iter().filter(|c| c.group == Group::SkipEmpty).map(|c| c.label.as_str()).collect();
    assert_eq!(skip, ["skip_empty true", "skip_empty false"]);
    // The groups come in Group::ALL's order.
    let order: Vec<usize> = cloud.iter().map(|c| Group::ALL.iter().position(|g| *g == c.group).unwrap()).collect();
    let first_volpath = cloud.iter().position(|c| c.group.is_volpath()).unwrap();
    assert!(cloud[..first_volpath].iter().all(|c| !c.group.is_volpath()));
    assert!(
        order[first_volpath - 5..first_volpath].iter().all(|i| *i == at(Group::Sampler) || *i == at(Group::SkipEmpty))
    );
    // A homogeneous medium has no empty cells to skip, but the samplers.
    let sphere = study::configs(&common::preset_with_small_bakes("homogeneous_sphere"), true);
    assert!(!sphere.iter().any(|c| c.group == Group::SkipEmpty));
    assert_eq!(sphere.iter().filter(|c| c.group == Group::Sampler).count(), 3);
}

#[test]
fn skipping_empty_space_keeps_the_error_curve_and_the_csv_reports_time_to_error() {
    let scene = common::preset_with_small_bakes("scratchapixel_noise");
    let (o, assets) = (options(), volscope::AssetSource::Embedded);
    let mut cache = volscope::render_scene::BakeCache::default();
    let reference = study::reference(&scene, &assets, &o, &mut cache).unwrap();
    let rows: Vec<study::Row> = study::configs(&scene, true)
        .iter()
        .filter(|c| c.group == Group::SkipEmpty)
        .map(|c| study::measure_config(&scene, &assets, c, &o, &reference, &mut cache).unwrap())
        .collect();
    let [on, off] = &rows[..] else { panic!("two skip-empty rows, got {}", rows.len()) };
    assert_eq!(on.fixed_frames, off.fixed_frames, "skip_empty changed the image");
    assert_eq!(on.fixed_time, off.fixed_time, "skip_empty changed the image");
    let errors = |r: &study::Row| -> Vec<(u32, f64)> { r.curve.points.iter().map(|p| (p.frames, p.error)).collect() };
    assert_eq!(errors(on), errors(off));
    assert_eq!(on.curve.points.len(), 4, "{:?}", on.curve);

    let csv = study::csv(&rows);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let tail = [
        "time_1pct_secs",
        "time_1pct_frames",
        "time_1pct_method",
        "time_0.1pct_secs",
        "time_0.1pct_frames",
        "time_0.1pct_method",
        "slope",
        "curve",
    ];
    assert_eq!(header[header.len() - tail.len()..], tail);
    for (line, r) in csv.lines().skip(1).zip(&rows) {
        // The label is quoted and has no comma, so the cells split cleanly.
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{line}");
        let at = |name: &str| cells[header.iter().position(|h| *h == name).unwrap()];
        for (i, target) in study::TIME_TO_TARGETS.iter().enumerate() {
            let pct = ["1pct", "0.1pct"][i];
            let method = at(&format!("time_{pct}_method"));
            match r.curve.time_to(*target) {
                None => assert!(method == "not_reached" && at(&format!("time_{pct}_secs")).is_empty(), "{line}"),
                Some(t) => {
                    assert!(["measured", "interpolated", "extrapolated"].contains(&method), "{line}");
                    let secs: f64 = at(&format!("time_{pct}_secs")).parse().unwrap();
                    assert!((secs - t.secs).abs() <= 1e-5 * t.secs, "{line}");
                }
            }
        }
        let curve: Vec<u32> = at("curve").split(' ').map(|p| p.split(':').next().unwrap().parse().unwrap()).collect();
        assert_eq!(curve, [1, 2, 4, 8], "{line}");
    }
}
