//! `volscope bench --volpath`, `bench --variant`, `bench --volpath-goals` and the study's volpath
//! groups, end to end through the binary at tiny sizes (rows printed, files
//! written; no timing is asserted), and the study's handling of volpath scenes:
//! the reference stays the ray marcher, the bounce sweep has its own, and the
//! denoiser's raw-against-denoised rows are there (and not for a marched scene).

use crate::common;
use crate::common::volscope;
use std::process::Output;
use volscope::study::{self, Group, ReferenceKind, StudyOptions};

fn ok(args: &[&str]) -> String {
    let out: Output = volscope(args);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{args:?} failed:\n{stderr}\n{stdout}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
    stdout.into_owned()
}

/// The cells of the markdown row that starts with `start`.
fn row<'a>(text: &'a str, start: &str) -> Vec<&'a str> {
    let line = text.lines().find(|l| l.starts_with(start)).unwrap_or_else(|| panic!("no row {start:?} in:\n{text}"));
    line.trim_matches('|').split('|').map(str::trim).collect()
}

fn number(cell: &str) -> f64 {
    cell.trim_end_matches('%').parse().unwrap_or_else(|e| panic!("{cell:?} is not a number: {e}"))
}

#[test]
fn bench_volpath_prints_single_and_multiple_scattering_rows_beside_the_marcher() {
    let text =
        ok(&["bench", "--volpath", "--preset", "homogeneous_sphere", "--width", "8", "--height", "8", "--frames", "1"]);
    // The marcher's table is still there, as before.
    assert!(text.contains("| scene | size | prepare (ms) | first frame (ms) | ms/frame |"), "{text}");
    row(&text, "| homogeneous_sphere | 8x8 |");
    for kind in ["single (1 bounce)", "multiple (64 bounces)"] {
        let cells = row(&text, &format!("| homogeneous_sphere | {kind} | 8x8 |"));
        assert_eq!(cells.len(), 12, "{cells:?}");
        // prepare, first frame, ms/frame, wall, samples/s, vertices/s, bounces/path, lookups, shadow lookups.
        let v: Vec<f64> = cells[3..].iter().map(|c| number(c)).collect();
        assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{cells:?}");
        assert!(v[4] > 0.0, "samples/s: {cells:?}");
        // Homogeneous: the shadow rays are a closed form.
        assert_eq!(v[8], 0.0, "{cells:?}");
    }
}

#[test]
fn bench_volpath_alone_counts_shadow_lookups_in_a_heterogeneous_medium() {
    let text = ok(&[
        "bench",
        "--volpath",
        "--no-marcher",
        "--preset",
        "baked_cloud",
        "--width",
        "8",
        "--height",
        "6",
        "--frames",
        "1",
    ]);
    assert!(!text.contains("general ms/frame"), "--no-marcher printed the marcher's table:\n{text}");
    let single = row(&text, "| baked_cloud | single (1 bounce) | 8x6 |");
    let multiple = row(&text, "| baked_cloud | multiple (64 bounces) | 8x6 |");
    assert!(number(single[11]) > 0.0, "{single:?}");
    assert!(number(multiple[9]) >= number(single[9]), "more bounces allowed, fewer taken: {single:?} {multiple:?}");
}

#[test]
fn bench_variants_alternate_and_print_one_row_each() {
    let text = ok(&[
        "bench",
        "--preset",
        "baked_cloud",
        "--width",
        "8",
        "--height",
        "8",
        "--frames",
        "2",
        "--set",
        "render.steps=16",
        "--variant",
        "preset",
        "--variant",
        "render.sampler=independent; render.skip_empty=false",
    ]);
    assert!(!text.contains("general ms/frame"), "--variant printed the marcher's table:\n{text}");
    for variant in ["preset", "render.sampler=independent; render.skip_empty=false"] {
        let cells = row(&text, &format!("| baked_cloud | {variant} | 8x8 |"));
        let (min, median) = (number(cells[4]), number(cells[5]));
        assert!(min > 0.0 && min <= median && median.is_finite(), "{cells:?}");
    }
    // A bad override in a variant names itself.
    let out = volscope(&["bench", "--preset", "baked_cloud", "--variant", "render.sampler=bogus", "--frames", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("render.sampler=bogus"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // An empty variant would be the preset under another name.
    for empty in ["", " ; ;"] {
        let out = volscope(&["bench", "--preset", "baked_cloud", "--variant", empty, "--frames", "1"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains("sets nothing"), "{empty:?}: {err}");
    }
}

#[test]
fn bench_scene_measures_a_grid_file_and_its_variants() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/blender/fluid_data_0012.vdb");
    let args = ["bench", "--scene", file, "--width", "8", "--height", "8", "--frames", "1"];
    // Without --variant: one row, the scene as it is.
    let text = ok(&args);
    assert_eq!(text.matches("| fluid_data_0012.vdb |").count(), 1, "{text}");
    let text = ok(&[&args[..], &["--variant", "preset", "--variant", "render.auto_bake=false"]].concat());
    for variant in ["preset", "render.auto_bake=false"] {
        let cells = row(&text, &format!("| fluid_data_0012.vdb | {variant} | 8x8 |"));
        assert!(number(cells[4]) > 0.0, "{cells:?}");
    }
    // A missing file names itself.
    let out = volscope(&["bench", "--scene", "no_such.vdb", "--frames", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("no_such.vdb") && !err.contains("panicked"), "{err}");
}

#[test]
fn bench_refuses_flags_that_leave_nothing_or_mix_the_goals_with_rows() {
    for (args, needle) in [
        (vec!["bench", "--no-marcher"], "nothing to measure"),
        (vec!["bench", "--volpath-goals", "--preset", "homogeneous_sphere"], "--preset"),
        (vec!["bench", "--goal-secs", "1"], "--volpath-goals"),
        (vec!["bench", "--volpath-goals", "--goal-secs", "0"], "seconds"),
        (vec!["bench", "--variant", "preset", "--volpath"], "--volpath"),
    ] {
        let out = volscope(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        assert!(err.contains(needle), "{args:?}: stderr lacks {needle:?}:\n{err}");
        assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    }
}

#[test]
fn bench_volpath_goals_print_both_goals() {
    let text = ok(&["bench", "--volpath-goals", "--width", "12", "--height", "12", "--goal-secs", "0.2"]);
    let a = row(&text, "| homogeneous_sphere, volpath max_bounces 1 | 12x12 |");
    assert!(!text.contains("not available"), "{text}");
    // At this size 1% is reached in well under the minute the goal gives it.
    assert!(number(a[4]) >= 1.0 && number(a[5]) <= 1.0, "spp, relative RMSE: {a:?}");
    let b = text.lines().find(|l| l.contains("| 12x12 |") && !l.contains("homogeneous_sphere")).expect("goal (b) row");
    let b: Vec<&str> = b.trim_matches('|').split('|').map(str::trim).collect();
    assert!(number(b[3]) >= 2.0, "at least two frames: {b:?}");
    assert!(number(b[6]) > 0.0 && number(b[6]).is_finite(), "relative noise: {b:?}");
    // The error from two runs with different seeds: positive (the runs differ)
    // and finite, over all pixels and over the volume's.
    assert_eq!(b.len(), 12, "{b:?}");
    let (error, volume) = (number(b[8]), number(b[9]));
    assert!(error > 0.0 && error.is_finite() && volume > 0.0 && volume.is_finite(), "two-run errors: {b:?}");
    assert!(b[11] == "yes" || b[11] == "no", "{b:?}");
    let named =
        if volscope::presets::PRESETS.iter().any(|(n, _)| *n == "ms_cloud") { "ms_cloud" } else { "dense_cloud" };
    assert!(b[0].starts_with(named), "{b:?}");
}

#[test]
fn bench_time_to_error_prints_a_row_per_sampler_and_sobol_is_not_slower_to_converge() {
    let text = ok(&[
        "bench",
        "--time-to-error",
        "--preset",
        "homogeneous_sphere",
        "--width",
        "16",
        "--height",
        "16",
        "--max-secs",
        "0.5",
        "--reference-frames",
        "512",
    ]);
    let mut slopes = Vec::new();
    for sampler in ["independent", "sobol", "blue_noise"] {
        let r = row(&text, &format!("| homogeneous_sphere | {sampler} |"));
        assert_eq!(r.len(), 8, "{r:?}");
        // 1 % is reached at this size well within the half second.
        assert!(r[5].contains(" s (") && !r[5].starts_with("not reached"), "time to 1 %: {r:?}");
        slopes.push(number(r[4]));
    }
    // Independent noise falls as frames^-0.5; sobol's error falls faster.
    assert!((-0.7..=-0.3).contains(&slopes[0]), "independent slope {slopes:?}");
    assert!(slopes[1] < slopes[0] - 0.15, "sobol slope {slopes:?}");
    // `--set` reaches every configuration and names itself in the label.
    let text = ok(&[
        "bench",
        "--time-to-error",
        "--preset",
        "homogeneous_sphere",
        "--set",
        "render.steps=8",
        "--width",
        "8",
        "--height",
        "8",
        "--max-secs",
        "0.2",
        "--reference-frames",
        "8",
    ]);
    row(&text, "| homogeneous_sphere (render.steps=8) | sobol |");
    // A flag of the time-to-error run without it is refused.
    let out = volscope(&["bench", "--max-secs", "3"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("time-to-error"));
}

#[test]
fn study_prints_the_volpath_groups_and_the_bounce_sweep() {
    let dir = common::temp_dir("study-volpath");
    let d = dir.display().to_string();
    let text = ok(&[
        "study",
        "--preset",
        "baked_cloud",
        "--quick",
        "--width",
        "8",
        "--height",
        "8",
        "--reference-frames",
        "2",
        "--out",
        &d,
        "--force",
    ]);
    for label in [
        "| energy_conserving 16 steps |",
        "| volpath, 1 bounce |",
        "| volpath, 1 bounce, delta tracking |",
        "| volpath, 1 bounce, ratio tracking |",
        "| volpath, 1 bounce, residual ratio tracking |",
        "| volpath, 1 bounce, majorant 4^3 |",
        "| volpath, 1 bounce, majorant 64^3 |",
        "| volpath, max_bounces 1 |",
        "| volpath, max_bounces 64 |",
        "Bounces, against volpath at 64 bounces",
    ] {
        assert!(text.contains(label), "study.md lacks {label:?}:\n{text}");
    }
    // The sweep's rows give their mean relative to the 64-bounce image.
    let one = row(&text, "| volpath, max_bounces 1 |");
    assert!(one[5].contains('%') && one[5].contains('±'), "{one:?}");
    for f in [
        "study.csv",
        "study.md",
        "error_vs_time.png",
        "error_vs_steps.png",
        "termination_bias.png",
        "time_to_1pct.png",
        "bounces.png",
    ] {
        assert!(dir.join(f).exists(), "{f} not written");
    }
    // The time-to-error columns, the sampler rows and the skip-empty pair.
    assert!(text.contains("| time to 1 % | time to 0.1 % | slope |"), "{text}");
    for label in ["| sampler independent |", "| sampler sobol |", "| sampler blue_noise |", "| skip_empty false |"] {
        assert!(text.contains(label), "study.md lacks {label:?}:\n{text}");
    }
    // A ray-marched scene has no denoiser rows (the denoiser is tuned for volpath's noise).
    assert!(!text.contains("### Denoiser"), "{text}");
    let csv = std::fs::read_to_string(dir.join("study.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains(
        ",reference,reference_mean,mean_std_error,bounces_per_path,lookups_per_sample,shadow_lookups_per_sample,time_1pct_secs,"
    ));
    let bounce_rows: Vec<&str> = csv.lines().filter(|l| l.contains(",bounces,")).collect();
    assert_eq!(bounce_rows.len(), 5, "{csv}");
    assert!(bounce_rows.iter().all(|l| l.contains(",volpath_64,")), "{csv}");
    assert!(csv.lines().filter(|l| l.contains(",steps,")).all(|l| l.contains(",marcher,")), "{csv}");
}

#[test]
fn the_study_of_a_volpath_scene_has_the_denoiser_rows() {
    let dir = common::temp_dir("study-denoise");
    let d = dir.display().to_string();
    let args = ["--quick", "--width", "12", "--height", "12", "--reference-frames", "4", "--out", &d, "--force"];
    let text = ok(&[&["study", "--preset", "ms_cloud"][..], &args[..]].concat());
    let section = text.split("### Denoiser: raw against denoised volpath").nth(1).unwrap_or_else(|| panic!("{text}"));
    let section = section.split("\n\n").take(3).collect::<Vec<_>>().join("\n\n");
    // --quick: 8 frames for the fixed-frame rows, so the denoiser's go to 32.
    for frames in [2, 4, 8, 16, 32] {
        let r = row(&section, &format!("| {frames} |"));
        assert_eq!(r.len(), 9, "a row of nine cells at {frames} frames: {r:?}");
        assert!(r[3].ends_with('%') && r[6].ends_with('%') && r[7].ends_with('%'), "{r:?}");
    }
    assert!(!section.contains("| 64 |"), "{section}");
}

#[test]
fn the_study_of_a_volpath_scene_keeps_the_marcher_as_its_reference() {
    let base = common::preset_with_small_bakes("homogeneous_sphere");
    let volpath = volscope::scene::load::apply_overrides(&base, &["render.integrator=volpath".to_string()]).unwrap();
    let o = StudyOptions { width: 8, height: 8, reference_frames: 2, ..StudyOptions::new(true) };
    let assets = volscope::AssetSource::Embedded;
    let mut cache = volscope::render_scene::BakeCache::default();
    let a = study::reference(&base, &assets, &o, &mut cache).unwrap();
    let b = study::reference(&volpath, &assets, &o, &mut cache).unwrap();
    assert_eq!(a.image.pixels, b.image.pixels, "the reference of a volpath scene is not the marcher's");
    // Every configuration names its integrator, so the scene's does not leak in.
    for c in study::configs(&volpath, true) {
        let want = if c.group.is_volpath() { "render.integrator=volpath" } else { "render.integrator=ray_march" };
        assert!(c.overrides.iter().any(|s| s == want), "{}: {:?}", c.label, c.overrides);
        assert_eq!(c.group.reference() == ReferenceKind::Bounces, c.group == Group::Bounces);
    }
    // The marcher's first rows are still where the GPU test takes them from.
    assert!(study::configs(&volpath, true).iter().take(6).all(|c| !c.group.is_volpath()));
    // The bounce sweep's reference is volpath at 64 bounces: brighter than single scattering.
    let bounces = study::bounce_reference(&base, &assets, &o, &mut cache).unwrap();
    assert!(bounces.mean > a.mean, "64 bounces {} vs the marcher {}", bounces.mean, a.mean);
}

#[test]
fn the_sweep_has_the_volpath_groups_where_they_apply() {
    let groups = |name: &str, o: &[&str]| -> Vec<Group> {
        let s = common::preset_with_small_bakes(name);
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        let s = volscope::scene::load::apply_overrides(&s, &o).unwrap();
        study::configs(&s, true).into_iter().map(|c| c.group).collect()
    };
    let homogeneous = groups("homogeneous_sphere", &[]);
    assert!(homogeneous.contains(&Group::Volpath) && homogeneous.contains(&Group::Bounces));
    // Transmittance is a closed form and the majorant one number in a homogeneous medium.
    assert!(!homogeneous.contains(&Group::Transmittance) && !homogeneous.contains(&Group::Majorant));
    let cloud = groups("scratchapixel_noise", &[]);
    assert_eq!(cloud.iter().filter(|g| **g == Group::Transmittance).count(), 3);
    assert_eq!(cloud.iter().filter(|g| **g == Group::Majorant).count(), 5);
    assert_eq!(cloud.iter().filter(|g| **g == Group::Bounces).count(), 5);
    // Nothing scatters: no bounces to sweep.
    assert!(!groups("homogeneous_sphere", &["medium.sigma_s=0"]).contains(&Group::Bounces));
}

#[test]
fn a_volpath_scene_passes_the_extremes_report() {
    for (name, bounces) in [("homogeneous_sphere", 64), ("scratchapixel_noise", 64), ("scratchapixel_noise", 1)] {
        let s = common::preset_with_small_bakes(name);
        let o = ["render.integrator=volpath".to_string(), format!("render.max_bounces={bounces}")];
        let scene = volscope::scene::load::apply_overrides(&s, &o).unwrap();
        let mut cache = volscope::render_scene::BakeCache::default();
        for case in study::extremes::cases() {
            let inputs = study::extremes::CaseInputs {
                scene: &scene,
                assets: &volscope::AssetSource::Embedded,
                case: &case,
                width: 6,
                height: 6,
            };
            let r = study::extremes::run_case(&inputs, &mut cache).unwrap();
            assert!(r.passes(), "{name} (volpath, {bounces} bounces): {r:?}");
            // The single-scattering bound is checked at one bounce in a grey medium
            // (these are), whatever the marcher's termination says, and only there.
            let want = (bounces == 1).then_some(0);
            assert_eq!(r.above_bound, want, "{name}, {bounces} bounces: {r:?}");
        }
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_bench_volpath_prints_a_row_for_every_configuration() {
    common::gpu();
    let text = ok(&[
        "bench",
        "--backend",
        "gpu",
        "--volpath",
        "--no-marcher",
        "--preset",
        "homogeneous_sphere",
        "--preset",
        "baked_cloud",
        "--width",
        "16",
        "--height",
        "16",
        "--frames",
        "1",
    ]);
    // A measured row, or one that says why volpath is not available there: never an abort.
    for name in ["homogeneous_sphere", "baked_cloud"] {
        for kind in ["single (1 bounce)", "multiple (64 bounces)"] {
            let cells = row(&text, &format!("| {name} | {kind} | 16x16 |"));
            assert!(cells[3].starts_with("not available") || number(cells[7]) > 0.0, "{cells:?}");
        }
    }
}

#[test]
fn bench_ms_goals_prints_raw_and_denoised_rows_and_caches_its_reference() {
    let dir = common::temp_dir("ms-goals");
    let args = [
        "bench",
        "--ms-goals",
        "--preset",
        "ms_cloud",
        "--width",
        "16",
        "--height",
        "16",
        "--reference-frames",
        "4",
        "--set",
        "render.bake_density=32",
        "--reference-dir",
        dir.to_str().unwrap(),
    ];
    let first = ok(&args);
    assert!(first.contains("(rendered in"), "the reference is rendered the first time:\n{first}");
    assert!(first.contains("reference 8 spp (4 per half)"), "{first}");
    for budget in ["1 s", "2 s", "5 s", "10 s"] {
        for shown in ["raw", "denoised"] {
            let cells = row(&first, &format!("| {budget} | {shown} |"));
            assert_eq!(cells.len(), 10, "{cells:?}");
            if cells[2] != "0" {
                // error, bias, rest and the measured RMSE are percentages.
                for c in &cells[5..9] {
                    number(c.trim_end_matches('%').trim());
                }
            }
        }
    }
    assert!(row(&first, "| 2 s | denoised |")[9].contains("<= 10 %"), "the goal is judged at 2 s");
    let albedo = row(&first, "| ms_cloud |");
    assert!(number(albedo[2]) >= 0.0 && albedo[3].ends_with('%'), "{albedo:?}");
    // The second run reads the reference from the cache.
    let second = ok(&args);
    assert!(second.contains("(cached)"), "{second}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "one cached reference file");
}
