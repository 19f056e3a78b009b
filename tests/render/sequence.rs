//! OpenVDB sequences: the frame a scene shows is read from its own file, the
//! range and the gaps come from the files, a sequence's fit is one placement for
//! every frame, and a missing frame is named.
//!
//! The fixture `tests/fixtures/sequence/blob_####.vdb` (four frames, made by
//! OpenVDB's Python bindings with `make.py` beside it) holds a Gaussian blob of
//! peak density 4 whose centre rises 0.25 world units per frame from y = -0.375.

use volscope::density::DensityField;
use volscope::scene::load::parse_scene;
use volscope::{AssetSource, RenderScene};

fn fixtures() -> AssetSource {
    AssetSource::Dir(std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sequence"))
}

fn scene_at(extra: &str) -> Result<RenderScene, volscope::error::SceneError> {
    let text = format!(
        "[volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n\
         [medium.density]\nkind = \"vdb\"\npath = \"blob_####.vdb\"\n{extra}"
    );
    let scene = parse_scene(&text, "sequence test").expect("parses");
    RenderScene::build(&scene, &fixtures())
}

/// The world y of the blob's centre in `frame`.
fn centre_y(frame: i64) -> f32 {
    -0.375 + 0.25 * (frame - 1) as f32
}

#[test]
fn each_frame_shows_its_own_file() {
    for frame in 1..=4 {
        let rs = scene_at(&format!("[animation]\nframe = {frame}")).unwrap();
        let d = &rs.medium.density;
        let here = d.density(glam::Vec3::new(0.0, centre_y(frame), 0.0));
        assert!(here > 3.0, "frame {frame}: density {here} at its own centre (peak 4)");
        for other in (1..=4).filter(|&o| o != frame) {
            let there = d.density(glam::Vec3::new(0.0, centre_y(other), 0.0));
            assert!(there < 0.5 * here, "frame {frame}: density {there} at frame {other}'s centre");
        }
        let shown = rs.shown_frame.as_ref().expect("a sequence");
        assert_eq!((shown.frame, shown.timeline.first, shown.timeline.last), (frame, 1, 4));
        assert!(rs.density_report.as_deref().unwrap().starts_with(&format!("frame {frame} of 1 to 4")));
    }
    // Without animation.frame the first frame is shown; %04d reads the same files.
    let rs = scene_at("").unwrap();
    assert_eq!(rs.shown_frame.unwrap().frame, 1);
    let text = "[medium.density]\nkind = \"vdb\"\npath = \"blob_%04d.vdb\"\n[animation]\nframe = 3";
    let rs = RenderScene::build(&parse_scene(text, "t").unwrap(), &fixtures()).unwrap();
    assert!(rs.medium.density.density(glam::Vec3::new(0.0, centre_y(3), 0.0)) > 3.0);
}

#[test]
fn a_frame_without_a_file_is_named_and_the_range_is_checked() {
    let e = scene_at("[animation]\nlast = 6\nframe = 5").unwrap_err().to_string();
    assert!(e.contains("blob_0005.vdb") && e.contains("5 to 6"), "{e}");
    let e = scene_at("[animation]\nframe = 9").unwrap_err().to_string();
    assert!(e.contains("animation.frame") && e.contains("1 to 4"), "{e}");
    let e = scene_at("[animation]\nfps = -1").unwrap_err().to_string();
    assert!(e.contains("animation.fps"), "{e}");
    let text = "[medium.density]\nkind = \"vdb\"\npath = \"none_####.vdb\"";
    let e = RenderScene::build(&parse_scene(text, "t").unwrap(), &fixtures()).unwrap_err().to_string();
    assert!(e.contains("no file matches") && e.contains("none_0001.vdb"), "{e}");
}

#[test]
fn a_fitted_sequence_has_one_placement_for_every_frame() {
    // Frame by frame, each blob would be centred; over the sequence the union of
    // the four boxes is, so the blob still rises from frame to frame.
    let ys: Vec<f32> = (1..=4)
        .map(|f| {
            // The sparse grid as placed (no auto bake's dense copy).
            let rs = scene_at(&format!("fit = true\n[animation]\nframe = {f}\n[render]\nauto_bake = false")).unwrap();
            let (lo, hi) = match &rs.medium.density {
                volscope::density::Density::Sparse(g) => g.world_bounds().unwrap(),
                other => panic!("{other:?}"),
            };
            assert!(lo.cmpge(glam::Vec3::splat(-1.0 - 1e-5)).all() && hi.cmple(glam::Vec3::splat(1.0 + 1e-5)).all());
            (lo.y + hi.y) * 0.5
        })
        .collect();
    for w in ys.windows(2) {
        let step = w[1] - w[0];
        assert!(step > 0.1, "the fitted blob rises from frame to frame: centres {ys:?}");
    }
    let spread = ys[3] - ys[0];
    assert!((spread - 3.0 * (ys[1] - ys[0])).abs() < 1e-3, "one scale for every frame: centres {ys:?}");
}
