//! `volscope simulate`: the solver's frames written as an OpenVDB sequence that
//! volscope plays back exactly as it renders the live simulation, and that
//! OpenVDB itself reads (grids, transforms, active voxels and values), with the
//! refusals made before the first step.

use crate::common::{temp_dir, volscope};
use std::path::Path;
use volscope::density::DensityField;
use volscope::scene::load::parse_scene;
use volscope::{AssetSource, RenderScene};

/// A small smoke scene: 12 x 16 x 12 cells in the box [-1, 1]^3.
const SMOKE: &str = "[volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n\
    [medium.density]\nkind = \"smoke\"\nresolution = [12, 16, 12]\n\
    [medium.emission]\nkind = \"blackbody\"\ngrid = \"temperature\"\n";

fn simulate(dir: &Path, frames: &str, extra: &[&str]) -> std::process::Output {
    let scene = dir.join("live.toml");
    std::fs::write(&scene, SMOKE).unwrap();
    let out = dir.join("sim");
    let mut args = vec!["simulate", scene.to_str().unwrap(), "--frames", frames, "--out", out.to_str().unwrap(), "-q"];
    args.extend(extra);
    volscope(&args)
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_written_sequence_plays_back_as_the_live_simulation_renders() {
    let dir = temp_dir("cli-simulate");
    let o = simulate(&dir, "3", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in 1..=3 {
        assert!(dir.join(format!("sim/smoke_{f:04}.vdb")).is_file(), "frame {f}");
    }
    // The scene written beside the frames plays them; frame 3 of it holds the
    // live simulation's frame 3 exactly (same voxels, same transform).
    let played = std::fs::read_to_string(dir.join("sim/smoke.toml")).unwrap();
    let mut seq = parse_scene(&played, "smoke.toml").unwrap();
    seq.animation.frame = Some(3);
    // The sparse grid as written, compared bit for bit (the auto bake's dense
    // copy agrees only to float rounding).
    seq.render.auto_bake = false;
    let seq = RenderScene::build(&seq, &AssetSource::Dir(dir.join("sim"))).unwrap();
    let mut live = parse_scene(SMOKE, "live").unwrap();
    live.animation.frame = Some(3);
    let live = RenderScene::build(&live, &AssetSource::Dir(dir.clone())).unwrap();
    assert_eq!(seq.frame(), Some(3));
    assert_eq!(live.frame(), Some(3));
    let mut nonzero = 0;
    for i in 0..2000 {
        let t = i as f32 / 2000.0;
        let p = glam::Vec3::new((t * 37.0).sin() * 0.9, t * 1.8 - 0.9, (t * 23.0).cos() * 0.9);
        let (a, b) = (seq.medium.density.density(p), live.medium.density.density(p));
        assert_eq!(a.to_bits(), b.to_bits(), "density at {p}: sequence {a}, live {b}");
        let (ea, eb) = (seq.medium.emission.as_ref().unwrap(), live.medium.emission.as_ref().unwrap());
        assert_eq!(ea.radiance(p), eb.radiance(p), "emission at {p}");
        nonzero += usize::from(a > 0.0);
    }
    assert!(nonzero > 20, "the probes reach the smoke: {nonzero} of 2000");

    // A second run would overwrite: refused before any step.
    let o = simulate(&dir, "3", &[]);
    assert!(stderr(&o).contains("already exist"), "{}", stderr(&o));
}

#[test]
fn refuses_scenes_that_are_not_smoke_and_bad_values() {
    let dir = temp_dir("cli-simulate-refusals");
    let o = volscope(&["simulate", "--preset", "ms_cloud", "--frames", "2", "--out", dir.join("x").to_str().unwrap()]);
    assert!(stderr(&o).contains("not a smoke simulation"), "{}", stderr(&o));
    let o = simulate(&dir, "2", &["--set", "medium.density.resolution=[0, 16, 12]"]);
    assert!(stderr(&o).contains("medium.density.resolution"), "{}", stderr(&o));
    let o = simulate(&dir, "2", &["--set", "medium.density.density_dissipation=-1"]);
    assert!(stderr(&o).contains("medium.density.density_dissipation"), "{}", stderr(&o));
    let o = simulate(&dir, "0", &[]);
    assert!(!o.status.success());
    assert!(!dir.join("sim/smoke_0001.vdb").exists(), "nothing written by a refused run");
}

/// Prints what OpenVDB reads of a file, one line per grid: name, value type,
/// class, active voxels, the world position of voxel (1, 2, 3), and the value
/// (one or three numbers) of voxel (5, 6, 5).
const PY_READ: &str = r#"
import sys
import pyopenvdb as vdb
for meta in vdb.readAllGridMetadata(sys.argv[1]):
    g = vdb.read(sys.argv[1], meta.name)
    v = g.getConstAccessor().getValue((5, 6, 5))
    v = list(v) if isinstance(v, tuple) else [v]
    w = list(g.transform.indexToWorld((1, 2, 3)))
    print(" ".join([g.name, g.valueTypeName, str(g.gridClass).replace(" ", "_"), str(g.activeVoxelCount())] + [repr(x) for x in w + v]))
"#;

#[test]
#[ignore = "needs python3-openvdb (apt; CI installs it)"]
fn openvdb_reads_the_simulated_frames() {
    let dir = temp_dir("cli-simulate-openvdb");
    let o = simulate(&dir, "4", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = dir.join("sim/smoke_0004.vdb");
    let py = std::process::Command::new("/usr/bin/python3")
        .args(["-c", PY_READ, path.to_str().unwrap()])
        .output()
        .unwrap_or_else(|e| panic!("cannot run /usr/bin/python3 (install python3-openvdb): {e}"));
    assert!(py.status.success(), "OpenVDB could not read {}: {}", path.display(), stderr(&py));
    let text = String::from_utf8(py.stdout).unwrap();
    let ours = volscope::vdb::VdbFile::open(&path).unwrap();
    // Cell (1, 2, 3) of 12 x 16 x 12 cells over [-1, 1]^3: its centre.
    let centre = [-1.0 + 1.5 * 2.0 / 12.0, -1.0 + 2.5 * 2.0 / 16.0, -1.0 + 3.5 * 2.0 / 12.0];
    let names: Vec<&str> = text.lines().map(|l| l.split(' ').next().unwrap()).collect();
    assert_eq!(names, ["density", "temperature", "velocity"], "{text}");
    for line in text.lines() {
        let f: Vec<&str> = line.split(' ').collect();
        let (name, value_type, class, active) = (f[0], f[1], f[2], f[3].parse::<u64>().unwrap());
        let nums: Vec<f64> = f[4..].iter().map(|x| x.parse().unwrap()).collect();
        for (w, c) in nums[..3].iter().zip(centre) {
            assert!((w - c).abs() < 1e-9, "{name}: voxel (1, 2, 3) at {:?}, the cell centre is {centre:?}", &nums[..3]);
        }
        let at = glam::IVec3::new(5, 6, 5);
        let (count, value): (u64, Vec<f64>) = if name == "velocity" {
            assert_eq!(value_type, "vec3s", "{line}");
            let g = ours.read_vec3_grid(name).unwrap();
            (g.tree.active_voxel_count(), voxel(&g.tree, at).map(f64::from).to_vec())
        } else {
            assert_eq!((value_type, class), ("float", "fog_volume"), "{line}");
            let g = ours.read_grid(name).unwrap();
            (g.tree.active_voxel_count(), vec![f64::from(voxel(&g.tree, at)[0])])
        };
        assert!(active > 0, "{name} has active voxels");
        assert_eq!(active, count, "{name}: active voxels, OpenVDB's and ours");
        assert_eq!(nums[3..].to_vec(), value, "{name} at (5, 6, 5), OpenVDB's and ours");
    }
}

/// The value of voxel `p` of `t` as components (OpenVDB's leaf order: x major).
fn voxel<T: volscope::vdb::VoxelValue>(t: &volscope::vdb::Tree<T>, p: glam::IVec3) -> [f32; 3] {
    for l in &t.leaves {
        let d = p - l.origin;
        if d.cmpge(glam::IVec3::ZERO).all() && d.cmplt(glam::IVec3::splat(8)).all() {
            return l.values[(d.x << 6 | d.y << 3 | d.z) as usize].components();
        }
    }
    t.background.components()
}
