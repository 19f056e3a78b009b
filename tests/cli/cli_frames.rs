//! `volscope render --frames`: one image per frame of a sequence, every refusal
//! made before anything is written.

use crate::common::{temp_dir, volscope};
use std::path::Path;

/// The fixture sequence's scene in `dir` (see `common::sequence_scene`).
fn sequence_scene(dir: &Path) -> std::path::PathBuf {
    crate::common::sequence_scene(dir, 32, 8, "")
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn renders_one_image_per_frame_and_the_frames_differ() {
    let dir = temp_dir("cli-frames");
    let scene = sequence_scene(&dir);
    let out = dir.join("out_####.exr");
    let args = |extra: &[&str]| {
        let mut a: Vec<String> =
            ["render", scene.to_str().unwrap(), "--out", out.to_str().unwrap()].iter().map(|s| s.to_string()).collect();
        a.extend(["--width", "24", "--height", "24", "--spp", "2", "-q"].iter().map(|s| s.to_string()));
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let o = volscope(&args(&["--frames", "2..4"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |f: i64| image::open(dir.join(format!("out_{f:04}.exr"))).unwrap().into_rgb32f();
    assert!(!dir.join("out_0001.exr").exists(), "frame 1 was not asked for");
    let (a, b) = (read(2), read(4));
    let diff: f32 = a.as_raw().iter().zip(b.as_raw()).map(|(p, q)| (p - q).abs()).sum();
    assert!(diff > 0.1, "frames 2 and 4 hold the blob at different heights: total difference {diff}");

    // A second run would overwrite: refused before anything is rendered, naming the files.
    let before = std::fs::metadata(dir.join("out_0002.exr")).unwrap().modified().unwrap();
    let o = volscope(&args(&["--frames", "1..4"]));
    assert!(!o.status.success() && stderr(&o).contains("already exist"), "{}", stderr(&o));
    assert!(!dir.join("out_0001.exr").exists(), "nothing written when one output exists");
    assert_eq!(std::fs::metadata(dir.join("out_0002.exr")).unwrap().modified().unwrap(), before);
}

#[test]
fn refuses_ranges_missing_frames_and_single_names() {
    let dir = temp_dir("cli-frames-refusals");
    let scene = sequence_scene(&dir);
    std::fs::remove_file(dir.join("blob_0003.vdb")).unwrap();
    let run = |frames: &str, out: &str| {
        let out = dir.join(out);
        volscope(&["render", scene.to_str().unwrap(), "--frames", frames, "--out", out.to_str().unwrap(), "-q"])
    };
    let o = run("1..4", "f_####.png");
    assert!(stderr(&o).contains("frames 3 of blob_####.vdb have no file"), "{}", stderr(&o));
    let o = run("1..9", "f_####.png");
    assert!(stderr(&o).contains("outside the sequence's frames 1 to 4"), "{}", stderr(&o));
    let o = run("1..2", "f.png");
    assert!(stderr(&o).contains("put #### (or %04d)"), "{}", stderr(&o));
    let o = run("x", "f_####.png");
    assert!(stderr(&o).contains("not a frame number"), "{}", stderr(&o));
    let o = volscope(&["render", "--preset", "ms_cloud", "--frames", "1..2", "--out", "/tmp/x_####.png"]);
    assert!(stderr(&o).contains("is not a sequence"), "{}", stderr(&o));
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().starts_with("f")));
}
