//! The real window: `tests/window-screenshot.sh` starts the viewer under Xvfb,
//! waits for accumulated frames and screenshots the screen; this test checks that
//! the rendered volume is visible in it. It needs Xvfb and ImageMagick, so it is
//! ignored by a plain `cargo test` and run by CI with `--include-ignored`.

use std::path::PathBuf;
use std::process::Command;

fn have(tool: &str) -> bool {
    Command::new("sh").arg("-c").arg(format!("command -v {tool}")).output().map(|o| o.status.success()).unwrap_or(false)
}

/// Runs `tests/window-screenshot.sh` on `what` (a preset, or `lesson=N`) for 15 s
/// and returns the screenshot and where it was written.
fn screenshot(what: &str, file: &str) -> (image::RgbImage, PathBuf) {
    screenshot_with(what, file, &[])
}

/// [`screenshot`] with the script's environment `env` (`KEYS`, `SHOTS`).
fn screenshot_with(what: &str, file: &str, env: &[(&str, &str)]) -> (image::RgbImage, PathBuf) {
    let missing: Vec<&str> = ["Xvfb", "import", "xdpyinfo"].into_iter().filter(|t| !have(t)).collect();
    assert!(missing.is_empty(), "{missing:?} not installed (apt-get install xvfb imagemagick x11-utils)");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(file);
    let _ = std::fs::remove_file(&out);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/window-screenshot.sh");
    let st = Command::new("bash")
        .args([script, env!("CARGO_BIN_EXE_volscope"), out.to_str().unwrap(), what, "15"])
        .envs(env.iter().copied())
        .output()
        .unwrap();
    assert!(st.status.success(), "{}\n{}", String::from_utf8_lossy(&st.stdout), String::from_utf8_lossy(&st.stderr));
    (image::open(&out).unwrap().into_rgb8(), out)
}

/// The render's extent in `shot`: the columns and rows, from first to last, holding
/// at least 200 pixels of the background (`is_background`; a small swatch of
/// its colour in the panel does not count), and how many such pixels there are.
fn extent(shot: &image::RgbImage, is_background: impl Fn(&image::Rgb<u8>) -> bool) -> ((u32, u32), (u32, u32), u64) {
    let (w, h) = shot.dimensions();
    let (mut cols, mut rows, mut count) = (vec![0u32; w as usize], vec![0u32; h as usize], 0u64);
    for (x, y, p) in shot.enumerate_pixels() {
        if is_background(p) {
            cols[x as usize] += 1;
            rows[y as usize] += 1;
            count += 1;
        }
    }
    // From the first to the last run of at least 4 such columns (rows): a
    // window manager's frame can add a stray line of the colour elsewhere.
    let span = |v: &[u32]| {
        let ok = |i: usize| v.get(i..i + 4).is_some_and(|w| w.iter().all(|&c| c >= 200));
        let first = (0..v.len()).find(|&i| ok(i)).unwrap_or(0);
        let last = (0..v.len()).rev().find(|&i| ok(i)).map_or(0, |i| i + 3);
        (first as u32, last as u32)
    };
    (span(&cols), span(&rows), count)
}

#[test]
#[ignore = "needs Xvfb, ImageMagick and x11-utils (and a Vulkan driver); run with --include-ignored"]
fn the_viewer_window_shows_the_volume() {
    let (shot, out) = screenshot("scratchapixel_homogeneous", "window-test.png");
    // The preset's sky-blue background (0.572, 0.772, 0.921) is sRGB (199, 228, 245).
    let sky = [199i32, 228, 245];
    let is_sky = |p: &image::Rgb<u8>| p.0.iter().zip(sky).all(|(c, s)| (*c as i32 - s).abs() <= 6);
    let ((x0, x1), (y0, y1), count) = extent(&shot, is_sky);
    assert!(
        count > 50_000,
        "the rendered background should fill a large area of the window; {count} sky pixels in {}",
        out.display()
    );
    // The sphere sits in the middle of the render: its centre region is not sky.
    let (cx, cy, r) = ((x0 + x1) / 2, (y0 + y1) / 2, ((x1 - x0) / 8).max(4));
    let (mut inside, mut volume) = (0u32, 0u32);
    for y in cy - r..cy + r {
        for x in cx - r..cx + r {
            inside += 1;
            volume += !is_sky(shot.get_pixel(x, y)) as u32;
        }
    }
    assert!(
        volume as f64 > 0.95 * inside as f64,
        "the volume should cover the render's centre: {volume}/{inside} in {}",
        out.display()
    );
}

#[test]
#[ignore = "needs Xvfb, ImageMagick and x11-utils (and a Vulkan driver); run with --include-ignored"]
fn the_lessons_window_opens_on_lesson_1_in_the_real_window() {
    let (shot, out) = screenshot("lesson=1", "window-lesson-test.png");
    // Lesson 1's scene: a white background (1, 1, 1) seen through an absorbing
    // sphere whose centre lets e^-1.6 = 0.20 through, sRGB 124. White fills
    // the render around the sphere, and a grey disc of about that value sits in it.
    let is_white = |p: &image::Rgb<u8>| p.0.iter().all(|&c| c >= 250);
    let ((x0, x1), (y0, y1), count) = extent(&shot, is_white);
    assert!(
        count > 50_000,
        "the lesson's white background should fill the render: {count} white pixels in {}",
        out.display()
    );
    let (cx, cy, r) = ((x0 + x1) / 2, (y0 + y1) / 2, ((x1 - x0) / 16).max(3));
    let (mut inside, mut grey) = (0u32, 0u32);
    for y in cy - r..cy + r {
        for x in cx - r..cx + r {
            inside += 1;
            grey += shot.get_pixel(x, y).0.iter().all(|&c| (105..=145).contains(&c)) as u32;
        }
    }
    assert!(
        grey as f64 > 0.9 * inside as f64,
        "the sphere's core (T = 0.2, sRGB about 124) should fill the render's centre: {grey}/{inside} in {}",
        out.display()
    );
}

#[test]
#[ignore = "needs Xvfb, openbox, xdotool, ImageMagick and x11-utils (and a Vulkan driver); run with --include-ignored"]
fn ctrl_s_in_the_real_window_under_a_window_manager_saves_a_screenshot() {
    let missing: Vec<&str> = ["openbox", "xdotool"].into_iter().filter(|t| !have(t)).collect();
    assert!(missing.is_empty(), "{missing:?} not installed (apt-get install openbox xdotool)");
    // A folder that does not exist yet: the viewer makes it at start.
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window-ctrl-s").join("shots");
    let _ = std::fs::remove_dir_all(shots.parent().unwrap());
    let (_, out) = screenshot_with(
        "homogeneous_sphere",
        "window-ctrl-s.png",
        &[("KEYS", "ctrl+s"), ("SHOTS", shots.to_str().unwrap())],
    );
    let names: Vec<String> = std::fs::read_dir(&shots)
        .map(|d| d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    for ext in ["png", "exr", "toml"] {
        assert_eq!(
            names.iter().filter(|n| n.starts_with("volscope-") && n.ends_with(ext)).count(),
            1,
            "Ctrl+S in the window should save one .{ext}: {names:?} in {} (screen: {})",
            shots.display(),
            out.display()
        );
    }
    let toml = names.iter().find(|n| n.ends_with(".toml")).unwrap();
    let text = std::fs::read_to_string(shots.join(toml)).unwrap();
    assert!(text.starts_with("# Saved by the volscope viewer: ") && text.contains(" spp, seed 0, backend "), "{text}");
}
