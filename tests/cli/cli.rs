//! The `volscope` binary end to end: renders that work, and refusals that print a
//! clear message, exit non-zero, never panic and never touch existing files.

use crate::common;
use crate::common::volscope;
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir(&format!("cli-{name}"))
}

/// Runs and expects failure with `needle` in stderr.
fn refuses<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S], needle: &str) {
    let out = volscope(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail; stderr: {err}");
    assert!(err.contains(needle), "{args:?}: stderr lacks {needle:?}:\n{err}");
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
}

fn small(out: &Path) -> Vec<String> {
    ["render", "--preset", "homogeneous_sphere", "--width", "8", "--height", "6", "--spp", "2", "-q", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
}

fn run_small(out: &Path, extra: &[&str]) -> Output {
    volscope(&run_args(out, extra))
}

#[test]
fn renders_png_and_exr_and_overrides_reach_the_scene() {
    let d = temp_dir("ok");
    let exr = d.join("a.exr");
    assert!(run_small(&exr, &[]).status.success());
    let img = image::open(&exr).unwrap().into_rgb32f();
    assert_eq!((img.width(), img.height()), (8, 6));
    // The top-left corner misses the sphere: black background, exactly.
    assert_eq!(img.get_pixel(0, 0).0, [0.0, 0.0, 0.0]);
    let bright = d.join("b.exr");
    assert!(run_small(&bright, &["--set", "background=[1, 0.5, 0.25]"]).status.success());
    let img = image::open(&bright).unwrap().into_rgb32f();
    assert_eq!(img.get_pixel(0, 0).0, [1.0, 0.5, 0.25]);
    let png = d.join("a.png");
    assert!(run_small(&png, &["--exposure", "-1"]).status.success());
    assert_eq!(image::open(&png).unwrap().width(), 8);
    // Only the two outputs are there: no temporary files left behind.
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 3);
}

#[test]
fn never_overwrites_without_force() {
    let d = temp_dir("overwrite");
    let out = d.join("keep.png");
    std::fs::write(&out, b"precious").unwrap();
    refuses(&small(&out), "already exists");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    assert!(run_small(&out, &["--force"]).status.success());
    assert_ne!(std::fs::read(&out).unwrap(), b"precious");
}

#[test]
fn refuses_invalid_values_with_the_key_in_the_message() {
    let d = temp_dir("invalid");
    let out = d.join("x.png");
    for (set, needle) in [
        ("medium.sigma_a=-1", "medium.sigma_a"),
        ("medium.sigma_s=nan", "medium.sigma_s"),
        ("medium.sigma_s=[1, inf, 0]", "medium.sigma_s"),
        ("medium.g=1.5", "medium.g"),
        ("medium.g=-1", "medium.g"),
        ("render.steps=0", "render.steps"),
        ("render.light_steps=0", "render.light_steps"),
        ("render.roulette_threshold=1.5", "render.roulette_threshold"),
        ("render.roulette_threshold=-0.1", "render.roulette_threshold"),
        ("render.roulette_d=0.5", "render.roulette_d"),
        ("render.step_length=0", "render.step_length"),
        ("camera.fov_y_deg=0", "camera.fov_y_deg"),
        ("camera.eye=[0, 0, 0]", "camera"),
        ("light.dir_to_light=[0, 0, 0]", "light.dir_to_light"),
        ("volume.radius=-2", "volume.radius"),
        ("medium.sigma_q=1", "sigma_q"),
        ("render.march=sideways", "sideways"),
        ("medium.density={ kind = \"grid\", path = \"x.vol\" }", "box"),
    ] {
        refuses(&run_args(&out, &["--set", set]), needle);
        assert!(!out.exists());
    }
    refuses(&run_args(&out, &["--exposure", "NaN"]), "finite");
    refuses(&run_args(&out, &["--width", "0"]), "width");
    refuses(&run_args(&out, &["--spp", "-3"]), "-3");
    refuses(&run_args(&out, &["--spp", "0"]), "spp");
    refuses(&run_args(&out, &["--set", "novalue"]), "KEY=VALUE");
    refuses(&["render", "--preset", "nope", "--out", "y.png"], "no preset named");
    refuses(&run_args(&d.join("x.jpg"), &[]), "unknown output format");
    refuses(&run_args(&d.join("missing/x.png"), &[]), "does not exist");
}

fn run_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = small(out);
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn refuses_missing_and_malformed_scene_files() {
    let d = temp_dir("files");
    let out = d.join("o.exr").display().to_string();
    let missing = d.join("missing.toml").display().to_string();
    refuses(&["render", &missing, "--out", &out], "missing.toml");
    let bad = d.join("bad.toml");
    std::fs::write(&bad, "[medium]\nsigma_a = 0.5\nsigma_s = [1, 2\n").unwrap();
    refuses(&["render", &bad.display().to_string(), "--out", &out], "line 3");
    let typo = d.join("typo.toml");
    std::fs::write(&typo, "[camera]\nfov = 30\n").unwrap();
    refuses(&["render", &typo.display().to_string(), "--out", &out], "fov");
}

#[test]
fn refuses_truncated_and_inconsistent_grids() {
    let d = temp_dir("grids");
    let out = d.join("o.exr").display().to_string();
    let good = d.join("good.vol");
    let st = volscope(&["bake", "--preset", "scratchapixel_noise", "--res", "8", "--out", &good.display().to_string()]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let bytes = std::fs::read(&good).unwrap();
    let scene = d.join("grid.toml");
    std::fs::write(&scene, "[volume]\nshape = \"box\"\n[medium]\ndensity = { kind = \"grid\", path = \"g.vol\" }\n")
        .unwrap();
    let sc = scene.display().to_string();
    let args = ["render", sc.as_str(), "--out", out.as_str(), "--width", "4", "--height", "4", "--spp", "1", "-q"];
    std::fs::write(d.join("g.vol"), &bytes).unwrap();
    let ok = volscope(&args);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    std::fs::remove_file(&out).unwrap();
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (bytes[..bytes.len() - 7].to_vec(), "file has"),
        (bytes[..30].to_vec(), "shorter than the 48-byte"),
        ([b"XYZ".as_slice(), &bytes[3..]].concat(), "bad magic"),
    ];
    let mut v = bytes.clone();
    v[3] = 1;
    cases.push((v, "version 1"));
    let mut v = bytes.clone();
    v[8..12].copy_from_slice(&2_000_000i32.to_le_bytes());
    v[12..16].copy_from_slice(&2_000_000i32.to_le_bytes());
    cases.push((v, "voxels would need"));
    for (data, needle) in cases {
        std::fs::write(d.join("g.vol"), &data).unwrap();
        refuses(&args, needle);
    }
    refuses(
        &["render", sc.as_str(), "--out", out.as_str(), "--set", "medium.density.path=\"nothere.vol\""],
        "nothere.vol",
    );
}

#[test]
fn bake_writes_a_grid_that_renders_and_refuses_to_overwrite() {
    let d = temp_dir("bake");
    let g = d.join("c.vol").display().to_string();
    assert!(volscope(&["bake", "--preset", "scratchapixel_noise", "--res", "16", "--out", &g]).status.success());
    let grid = volscope::density::vol_file::read_vol(Path::new(&g)).unwrap();
    assert_eq!(grid.resolution(), glam::UVec3::splat(16));
    assert!(grid.max_value() > 1.0);
    refuses(&["bake", "--preset", "scratchapixel_noise", "--res", "16", "--out", &g], "already exists");
    refuses(&["bake", "--preset", "scratchapixel_noise", "--res", "1", "--out", &g], "res");
}

#[test]
fn bake_refuses_before_baking_what_it_could_not_write_or_read_back() {
    let d = temp_dir("bake-refusals");
    let kept = d.join("kept.vol");
    std::fs::write(&kept, b"the user's file").unwrap();
    let k = kept.display().to_string();
    // 700^3 voxels is over the .vol reader's 2^28: refused before 1.4 GB are
    // computed and written (--force or not, the existing file stays).
    refuses(&["bake", "--preset", "homogeneous_sphere", "--res", "700", "--force", "--out", &k], "268435456");
    assert_eq!(std::fs::read(&kept).unwrap(), b"the user's file");
    // A noise scene too (its own light bake is not made for `bake`).
    refuses(&["bake", "--preset", "scratchapixel_noise", "--res", "1024", "--force", "--out", &k], "1073741824 voxels");
    let exr = d.join("grid.exr").display().to_string();
    refuses(&["bake", "--preset", "homogeneous_sphere", "--res", "8", "--out", &exr], "must be a .vol file");
    let nodir = d.join("nodir").join("g.vol").display().to_string();
    refuses(&["bake", "--preset", "homogeneous_sphere", "--res", "8", "--out", &nodir], "output folder");
    assert!(std::fs::read_dir(&d).unwrap().count() == 1, "only kept.vol is there");
}

#[test]
fn set_values_with_line_breaks_or_huge_integers_are_checked() {
    let d = temp_dir("set-values");
    let out = d.join("x.png");
    // Without the check the second line was silently dropped (or became a key).
    for set in ["medium.g=0.5\nmedium.g=5", "medium.sigma_a=1\nrender.steps=0"] {
        let mut args = small(&out);
        args.extend(["--set".into(), set.into()]);
        refuses(&args, "one line");
    }
    // An integer beyond i64 is a number, refused by its range, not called a string.
    let mut args = small(&out);
    args.extend(["--set".into(), "display.exposure=10000000000000000000".into()]);
    refuses(&args, "display.exposure");
    let err = String::from_utf8_lossy(&volscope(&args).stderr).into_owned();
    assert!(!err.contains("string"), "{err}");
    // A flag out of range is named as the flag, with the key it sets.
    let mut args = small(&out);
    args.extend(["--exposure".into(), "1e19".into()]);
    refuses(&args, "'--exposure <EXPOSURE>': must lie in [-64, 64] stops (it sets display.exposure)");
    // |g| below 1 that rounds to 1 in f32 says so.
    let mut args = small(&out);
    args.extend(["--set".into(), "medium.g=0.99999999".into()]);
    refuses(&args, "single precision");
    assert!(!out.exists());
}

#[test]
fn help_and_presets_list() {
    let out = volscope(&["render", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in ["--out", "--width", "--height", "--spp", "--seed", "--exposure", "--set", "--preset", "--force"] {
        assert!(text.contains(flag), "help lacks {flag}");
    }
    let list = String::from_utf8_lossy(&volscope(&["presets"]).stdout).into_owned();
    for (name, _) in volscope::presets::PRESETS {
        assert!(list.contains(name));
    }
}

#[test]
fn view_refuses_what_it_cannot_open_before_opening_a_window() {
    let dir = temp_dir("view-refusals");
    let readme = format!("{}/assets/vdb/README.md", env!("CARGO_MANIFEST_DIR"));
    refuses(
        &["view", &readme],
        "volscope opens scene files (.toml), OpenVDB files (.vdb) and Mitsuba grid files (.vol)",
    );
    refuses(&["view", "--backend", "cuda"], "expected \"auto\", \"cpu\" or \"gpu\"");
    // A screenshot folder that cannot be made (a file is in the way) is said at start.
    let file = dir.join("a-file");
    std::fs::write(&file, b"keep").unwrap();
    let inside = file.join("shots");
    refuses(&["view", "--screenshot-dir", inside.to_str().unwrap()], "--screenshot-dir");
    assert_eq!(std::fs::read(&file).unwrap(), b"keep");
}

#[test]
fn a_grid_file_renders_by_the_scene_made_for_it() {
    let dir = temp_dir("grid-file-render");
    for grid in ["assets/vdb/two_grids.vdb", "assets/grids/cloud64.vol"] {
        let out = dir.join(format!("{}.png", grid.replace('/', "_")));
        let path = format!("{}/{grid}", env!("CARGO_MANIFEST_DIR"));
        let st = volscope(&[
            "render",
            &path,
            "--width",
            "24",
            "--height",
            "24",
            "--spp",
            "2",
            "-q",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(st.status.success(), "{grid}: {}", String::from_utf8_lossy(&st.stderr));
        // The volume is in view: the image is not the flat background.
        let img = image::open(&out).unwrap().into_rgb8();
        let first = *img.get_pixel(0, 0);
        assert!(img.pixels().any(|p| p.0.iter().zip(first.0).any(|(a, b)| a.abs_diff(b) > 8)), "{grid}: a flat image");
    }
}

#[test]
fn render_denoise_writes_the_denoised_image_beside_the_raw_one_and_refuses_bad_settings() {
    let dir = temp_dir("denoise");
    let out = dir.join("cloud.exr");
    let args = |extra: &[&str]| -> Vec<String> {
        ["render", "--preset", "ms_cloud", "--width", "24", "--height", "24", "--spp", "4", "-q", "--out"]
            .iter()
            .map(|s| s.to_string())
            .chain([out.display().to_string()])
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    let done = volscope(&args(&["--denoise", "both", "--set", "render.bake_density=32"]));
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let read = |p: &Path| image::open(p).unwrap().into_rgb32f().into_raw();
    let (raw, denoised) = (read(&out), read(&dir.join("cloud.denoised.exr")));
    assert_eq!(raw.len(), denoised.len());
    assert_ne!(raw, denoised, "the denoised image differs from the raw mean");
    // Neither is overwritten without --force: the refusal comes before the render.
    std::fs::remove_file(&out).unwrap();
    refuses(&args(&["--denoise", "both"]), "cloud.denoised.exr already exists");
    assert!(!out.exists(), "nothing was written");
    refuses(&args(&["--denoise", "denoised", "--set", "denoise.strength=100"]), "denoise.strength");
    refuses(&args(&["--denoise", "sharp"]), "invalid value 'sharp'");
}
