//! The OpenVDB commands and bad files through the binary: `info` and `convert`
//! work on the fixtures, and a bad file is a clear error that writes nothing.

use crate::common;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/vdb").join(name)
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn info_lists_grids_types_bounds_and_transforms() {
    let o = common::volscope(&["info".as_ref(), fixture("two_grids.vdb").as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "grid \"density\"",
        "grid \"temperature\"",
        "active voxels: 7208",
        "[0, 0, 0] .. [23, 23, 23]",
        "UniformScaleTranslateMap",
        "0 .. 2000",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    let o = common::volscope(&["info".as_ref(), fixture("vector.vdb").as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("not a scalar float grid"));
    // Vector grids are listed with their class and vector type.
    let o = common::volscope(&["info".as_ref(), fixture("velocity.vdb").as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "class \"unknown\", vector type \"contravariant relative\", cell-centred",
        "vector grid of half components",
        "class \"staggered\", vector type \"invariant\", staggered",
        "active voxels: 60 (4 leaves, 0 tiles)",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
}

#[test]
fn convert_writes_a_vol_that_renders_like_the_vdb() {
    let dir = common::temp_dir("cli_vdb_convert");
    let out = dir.join("blob.vol");
    let o = common::volscope(&[
        "convert".as_ref(),
        fixture("blob_float.vdb").as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let grid = volscope::density::vol_file::read_vol(&out).unwrap();
    // The widened active box (24 + 2 voxels) at the grid's own voxels.
    assert_eq!(grid.resolution(), glam::UVec3::splat(26));
    // Its cell centres are the VDB's voxels: voxel (1 + i) of the .vol is blob voxel i.
    let twin = volscope::density::vol_file::read_vol(&fixture("blob_twin.vol")).unwrap();
    for (i, j, k) in [(0, 0, 0), (11, 12, 13), (23, 5, 17)] {
        assert!((grid.voxel(i + 1, j + 1, k + 1) - twin.voxel(i, j, k)).abs() < 1e-6);
    }
    // An existing output is not replaced without --force.
    let o = common::volscope(&[
        "convert".as_ref(),
        fixture("blob_float.vdb").as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("already exists"), "{}", stderr(&o));
    // Only .vol is written, whatever the name says.
    let exr = dir.join("blob.exr");
    let o = common::volscope(&[
        "convert".as_ref(),
        fixture("blob_float.vdb").as_os_str(),
        "--out".as_ref(),
        exr.as_os_str(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("must be a .vol file"), "{}", stderr(&o));
    assert!(!exr.exists());
    // More voxels than a .vol may hold is refused before resampling.
    let big = dir.join("big.vol");
    let o = common::volscope(&[
        "convert".as_ref(),
        fixture("blob_float.vdb").as_os_str(),
        "--res".as_ref(),
        "1024".as_ref(),
        "--out".as_ref(),
        big.as_os_str(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("268435456"), "{}", stderr(&o));
    assert!(!big.exists());
}

#[test]
fn bad_files_are_clear_errors_and_write_nothing() {
    let dir = common::temp_dir("cli_vdb_bad");
    let bytes = std::fs::read(fixture("blob_float.vdb")).unwrap();
    let truncated = dir.join("truncated.vdb");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let not_vdb = dir.join("not.vdb");
    std::fs::write(&not_vdb, b"this is not an OpenVDB file at all").unwrap();
    let cases: [(&PathBuf, &str, Option<&str>); 5] = [
        (&truncated, "truncated", None),
        (&not_vdb, "not an OpenVDB file", None),
        (&fixture("rotated.vdb"), "AffineMap", None),
        (&fixture("two_grids.vdb"), "no grid named \"smoke\"", Some("smoke")),
        (&fixture("vector.vdb"), "not a scalar float grid", Some("velocity")),
    ];
    for (i, (file, want, grid)) in cases.iter().enumerate() {
        let vol = dir.join(format!("out{i}.vol"));
        let mut args = vec!["convert".into(), file.as_os_str().to_owned(), "--out".into(), vol.as_os_str().to_owned()];
        if let Some(g) = grid {
            args.extend(["--grid".into(), (*g).into()]);
        }
        let o = common::volscope(&args);
        assert!(!o.status.success(), "{file:?} converted");
        assert!(stderr(&o).contains(want), "{file:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        assert!(!vol.exists(), "{vol:?} written");
        // The same through a scene: a render names the key and writes no image.
        let png = dir.join(format!("out{i}.png"));
        let density = match grid {
            Some(g) => format!("medium.density={{ kind = \"vdb\", path = \"{}\", grid = \"{g}\" }}", file.display()),
            None => format!("medium.density={{ kind = \"vdb\", path = \"{}\" }}", file.display()),
        };
        let o = common::volscope(&[
            "render",
            "--preset",
            "homogeneous_sphere",
            "--set",
            &density,
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "-q",
            "--out",
            &png.to_string_lossy(),
        ]);
        assert!(!o.status.success(), "{file:?} rendered");
        assert!(stderr(&o).contains("medium.density"), "{file:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{file:?}: {}", stderr(&o));
        assert!(!png.exists(), "{png:?} written");
    }
}
