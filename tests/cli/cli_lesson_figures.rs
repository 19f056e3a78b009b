//! `volscope lesson [N] --figures DIR` end to end: one run writes every lesson's
//! figures, and every file the Markdown lists name exists and opens (PNG and
//! EXR at the asked size, a figure pair twice as wide, plots at their own, SVG
//! documents with lines), each scene TOML in them parses, lesson 13's order
//! images are ordered by brightness as its check measures, and lesson 12's pair
//! shows the cloud darker with one bounce than with many; a second run without
//! `--overwrite` is refused naming a file and changes nothing; bad values are
//! refused with a message.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;
use volscope::lessons::{self, figures};

/// The size the test renders at.
const SIZE: u32 = 48;

fn volscope<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_volscope")).args(args).output().expect("running volscope")
}

/// A fresh path under the system's temporary folder (not created).
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("volscope-lesson-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["lesson"].iter().map(|s| s.to_string()).collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a.extend(["--figures".into(), dir.display().to_string()]);
    a.extend(["--size", &SIZE.to_string(), "--frames", "2"].iter().map(|s| s.to_string()));
    a
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The targets of the Markdown links `[..](target)` in `md`, in order, without
/// repeats.
fn links(md: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            let target = rest[..j].to_string();
            if !target.contains(char::is_whitespace) && !out.contains(&target) {
                out.push(target);
            }
        }
    }
    out
}

/// The ```toml blocks of `md`.
fn toml_blocks(md: &str) -> Vec<String> {
    md.split("```toml\n").skip(1).filter_map(|b| b.split("\n```").next().map(str::to_string)).collect()
}

/// Each file of `dir` with its bytes and modification time.
fn snapshot(dir: &Path) -> BTreeMap<String, (Vec<u8>, SystemTime)> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let m = e.metadata().unwrap().modified().unwrap();
            (e.file_name().to_string_lossy().into_owned(), (std::fs::read(e.path()).unwrap(), m))
        })
        .collect()
}

/// A rendered image (`lesson_NN.png`, `_a`, `_b`, `_ab`) rather than a plot.
fn is_render(file: &str) -> bool {
    let stem = file.trim_end_matches(".png").trim_end_matches(".exr");
    let rest = stem.strip_prefix("lesson_").unwrap_or("");
    let (digits, tail) = rest.split_at(rest.find(|c: char| !c.is_ascii_digit()).unwrap_or(rest.len()));
    !digits.is_empty() && ["", "_a", "_b", "_ab"].contains(&tail)
}

/// The stems of every lesson's figure pair (`lesson_12_bounces`).
fn pair_stems() -> Vec<String> {
    let pairs = lessons::all().iter().filter_map(|l| l.figure_pair.map(|p| (l.number, p.name)));
    pairs.map(|(n, name)| format!("{}_{name}", figures::lesson_stem(n))).collect()
}

/// The stems of every lesson's images (`lesson_13_order1`): rendered at the asked size.
fn image_stems() -> Vec<String> {
    let named =
        lessons::all().iter().flat_map(|l| l.images.iter().flat_map(|i| i.names.iter().map(|(n, _)| (l.number, *n))));
    named.map(|(n, name)| format!("{}_{name}", figures::lesson_stem(n))).collect()
}

/// The size a PNG or EXR `file` must have: a rendered image (a lesson's, or
/// one side of a figure pair) the asked size, a pair two of them and a
/// column, a plot its own.
fn expected_size(file: &str) -> (u32, u32) {
    let stem = file.trim_end_matches(".png").trim_end_matches(".exr");
    let pairs = pair_stems();
    if pairs.iter().any(|p| p == stem) {
        (figures::pair_width_px(SIZE), SIZE)
    } else if is_render(file)
        || image_stems().iter().any(|s| s == stem)
        || pairs.iter().any(|p| [format!("{p}_a"), format!("{p}_b")].iter().any(|s| s == stem))
    {
        (SIZE, SIZE)
    } else {
        figures::PLOT_SIZE
    }
}

/// The mean of the left and of the right image of the figure pair `path`
/// (8-bit values, the white column left out).
fn pair_halves_mean(path: &Path) -> (f64, f64) {
    let img = image::open(path).unwrap().into_rgb8();
    let mean = |xs: std::ops::Range<u32>| {
        let n = f64::from(xs.len() as u32 * img.height() * 3);
        let sum: u64 = xs
            .flat_map(|x| (0..img.height()).map(move |y| (x, y)))
            .map(|(x, y)| img.get_pixel(x, y).0.iter().map(|&c| u64::from(c)).sum::<u64>())
            .sum();
        sum as f64 / n
    };
    (mean(0..SIZE), mean(img.width() - SIZE..img.width()))
}

/// Asserts `file` in `dir` exists and opens as what its extension says.
fn check_file(dir: &Path, file: &str) {
    let path = dir.join(file);
    assert!(path.is_file(), "{file} is listed but missing");
    if file.ends_with(".png") || file.ends_with(".exr") {
        let img = image::open(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
        let want = expected_size(file);
        assert_eq!((img.width(), img.height()), want, "{file}");
        if file.ends_with(".exr") {
            assert!(img.into_rgb32f().pixels().all(|p| p.0.iter().all(|c| c.is_finite())), "{file}: non-finite");
        }
    } else if file.ends_with(".svg") {
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{file}: not an SVG document");
        assert!(svg.contains("<polyline") || svg.contains("<path"), "{file}: no lines");
    } else {
        panic!("{file}: unexpected kind of file");
    }
}

#[test]
fn writes_every_lessons_figures_that_open_and_never_overwrites() {
    let dir = temp_dir("all");
    let a = args(&dir, &[]);
    let out = volscope(&a);
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();

    let index = std::fs::read_to_string(dir.join(figures::INDEX_FILE)).unwrap();
    let lists = links(&index);
    let expected: Vec<String> = lessons::all().iter().map(|l| figures::markdown_file(l.number)).collect();
    assert_eq!(lists, expected, "the index links every lesson's list, in order");

    let mut listed = vec![figures::INDEX_FILE.to_string()];
    for list in &lists {
        let md = std::fs::read_to_string(dir.join(list)).unwrap_or_else(|e| panic!("{list}: {e}"));
        let files = links(&md);
        let stem = list.trim_end_matches("_figures.md");
        for ext in ["png", "exr"] {
            assert!(files.contains(&format!("{stem}.{ext}")), "{list} lacks {stem}.{ext}: {files:?}");
        }
        for f in &files {
            check_file(&dir, f);
            assert!(stdout.contains(f.as_str()), "{f} was not printed:\n{stdout}");
        }
        // Every image's scene is there, and each block parses as a scene.
        let blocks = toml_blocks(&md);
        assert!(!blocks.is_empty(), "{list} has no scene TOML");
        for b in &blocks {
            volscope::scene::load::parse_scene(b, list).unwrap_or_else(|e| panic!("{list}: a scene block: {e}"));
        }
        assert!(md.contains(&format!("--out {stem}.png")), "{list}: no render command for {stem}.png");
        // A comparison's sides and split screen come together.
        let sides = ["_a.png", "_b.png", "_ab.png"].map(|s| files.contains(&format!("{stem}{s}")));
        assert!(sides.iter().all(|&s| s) || sides.iter().all(|&s| !s), "{list}: {sides:?}");
        listed.push(list.clone());
        listed.extend(files);
    }
    // Lesson 12's pair teaches what its flat furnace cannot: one bounce leaves
    // the bright cloud darker than 64 do.
    let pairs = pair_stems();
    assert_eq!(pairs, ["lesson_12_bounces"], "lesson 12 has its pair");
    assert!(listed.contains(&format!("{}.png", pairs[0])), "the pair is listed");
    let (one, many) = pair_halves_mean(&dir.join(format!("{}.png", pairs[0])));
    eprintln!("lesson 12's pair: mean {one:.1} with one bounce, {many:.1} with 64");
    assert!(one < 0.9 * many, "one bounce {one:.1} should be darker than 64 bounces {many:.1}");

    // Lesson 13's images of one render by order: orders 3+ carry most of the
    // bright cloud's light (69 % against order 1's 16 % in its check), so
    // their image is the brighter; the order images leave out the sky (order 0).
    let images = image_stems();
    for s in &images {
        assert!(listed.contains(&format!("{s}.png")), "{s}.png is listed");
    }
    let of = |n: u32| images.iter().filter(|s| s.starts_with(&format!("{}_", figures::lesson_stem(n)))).count();
    assert_eq!(of(13), 4, "lesson 13's orders 1, 2, 3+ and its raw | denoised split: {images:?}");
    // Lesson 14's plume at three frames, and its check's mass and divergence per step.
    assert_eq!(of(14), 3, "lesson 14's plume at frames 8, 16, 32: {images:?}");
    for plot in ["mass", "divergence"] {
        for ext in ["png", "svg"] {
            assert!(listed.contains(&format!("lesson_14_{plot}.{ext}")), "lesson 14's {plot} plot ({ext})");
        }
    }
    let mean = |stem: &str| {
        let img = image::open(dir.join(format!("lesson_13_{stem}.png"))).unwrap().into_rgb8();
        img.pixels().map(|p| p.0.iter().map(|&c| f64::from(c)).sum::<f64>()).sum::<f64>()
            / f64::from(img.width() * img.height() * 3)
    };
    let (first, high, split) = (mean("order1"), mean("order3plus"), mean("raw_denoised"));
    eprintln!("lesson 13: mean {first:.1} (order 1), {high:.1} (orders 3+), {split:.1} (raw | denoised)");
    assert!(first < high && high < split, "order 1 {first:.1} < orders 3+ {high:.1} < everything {split:.1}");

    // Nothing unlisted, no temporary files left behind.
    let mut on_disk: Vec<String> = snapshot(&dir).into_keys().collect();
    on_disk.sort();
    listed.sort();
    assert_eq!(on_disk, listed);

    // Again without --overwrite: refused, naming a file, and nothing changes.
    let before = snapshot(&dir);
    let again = volscope(&a);
    let err = stderr(&again);
    assert!(!again.status.success(), "a second run should fail");
    assert!(err.contains("already exist") && err.contains("lesson_01.png"), "{err}");
    assert!(err.contains("--overwrite") && !err.contains("panicked"), "{err}");
    assert_eq!(snapshot(&dir), before, "a refused run changed files");

    // With --overwrite, one lesson is written again.
    let first = lessons::all()[0].number.to_string();
    let over = volscope(&args(&dir, &[&first, "--overwrite"]));
    assert!(over.status.success(), "{}", stderr(&over));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_existing_file_stops_the_lesson_before_anything_is_written() {
    let dir = temp_dir("one");
    std::fs::create_dir_all(&dir).unwrap();
    let l = &lessons::all()[0];
    let md = figures::markdown_file(l.number);
    std::fs::write(dir.join(&md), "mine").unwrap();
    let out = volscope(&args(&dir, &[&l.number.to_string()]));
    let err = stderr(&out);
    assert!(!out.status.success() && err.contains(&md), "{err}");
    assert_eq!(std::fs::read_to_string(dir.join(&md)).unwrap(), "mine");
    assert_eq!(snapshot(&dir).len(), 1, "something was written: {:?}", snapshot(&dir).keys());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn refuses_bad_values_with_a_clear_message() {
    let dir = temp_dir("bad");
    let d = dir.display().to_string();
    let refused = |a: &[&str], needles: &[&str]| {
        let out = volscope(a);
        let err = stderr(&out);
        assert!(!out.status.success(), "{a:?} should fail");
        for n in needles {
            assert!(err.contains(n), "{a:?}: stderr lacks {n:?}:\n{err}");
        }
        assert!(!err.contains("panicked"), "{a:?} panicked:\n{err}");
    };
    refused(&["lesson", "--figures", &d, "--frames", "0"], &["--frames", "0", "1..="]);
    refused(&["lesson", "--figures", &d, "--size", "0"], &["--size", "0", "1..="]);
    refused(&["lesson", "--figures", &d, "--size", "100000"], &["--size", "100000"]);
    refused(&["lesson", "--size", "64"], &["--figures"]);
    refused(&["lesson", "--figures", &d, "--width", "64"], &["--width"]);
    let known = lessons::all().iter().map(|l| l.number.to_string()).collect::<Vec<_>>().join(", ");
    refused(&["lesson", "999", "--figures", &d], &["there is no lesson 999", &known]);
    assert!(!dir.exists(), "a refused run created {d}");
}
