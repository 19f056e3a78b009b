//! A vdb density turned by `medium.density.transform.rotate` and `up`: the
//! turned grid is the grid looked up at the turned-back point (no resampling),
//! Z-up files stand upright with `up = "z"`, a zero turn changes no bit, a
//! quarter turn about x is the Z-up turn, every bound stays conservative, and
//! rotations that are not numbers are refused naming the key.
//!
//! The order is Blender's "XYZ Euler": about x first, then y, then z (`Rz * Ry *
//! Rx`), checked here against glam's own axis rotations. `up = "z"` is the turn
//! `(x, y, z) -> (x, z, -y)`, i.e. `rotate = [-90, 0, 0]`; `rotate = [90, 0, 0]`
//! after it is no turn at all.

use glam::{DMat3, DVec3, IVec3, UVec3, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use volscope::density::SparseGrid;
use volscope::render_scene::vdb::{VdbDensity, load};
use volscope::scene::{TransformDesc, UpAxis, VdbDesc};
use volscope::{AssetSource, RenderScene};

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/vdb")
}

fn desc(path: &str, up: UpAxis, transform: Option<TransformDesc>) -> VdbDesc {
    VdbDesc { path: path.into(), grid: Some("density".into()), scale: 1.0, up, transform, fit: false }
}

fn turned(rotate: [f64; 3]) -> Option<TransformDesc> {
    Some(TransformDesc { rotate, ..TransformDesc::default() })
}

fn plume(up: UpAxis, transform: Option<TransformDesc>) -> VdbDensity {
    load(&desc("plume.vdb", up, transform), &AssetSource::Dir(assets())).unwrap()
}

/// A deterministic sequence in [0, 1) (the render tests' other helpers use the
/// renderer's own RNG; a plain LCG is enough for picking points).
struct Points(u64);

impl Points {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        lo + (hi - lo) * Vec3::new(self.next(), self.next(), self.next())
    }
}

/// Blender's XYZ Euler from glam's axis rotations, independent of volscope's.
fn blender_xyz(deg: [f64; 3]) -> DMat3 {
    let r = deg.map(f64::to_radians);
    DMat3::from_rotation_z(r[2]) * DMat3::from_rotation_y(r[1]) * DMat3::from_rotation_x(r[0])
}

#[test]
fn a_turned_grid_is_the_grid_looked_up_at_the_turned_back_point() {
    let plain = plume(UpAxis::Y, None).grid;
    let max = plain.max_value();
    let (lo, hi) = plain.world_bounds().unwrap();
    for deg in [[30.0, 0.0, 0.0], [0.0, -47.0, 0.0], [30.0, -47.0, 112.5], [-90.0, 180.0, 90.0]] {
        let grid = plume(UpAxis::Y, turned(deg)).grid;
        let r = blender_xyz(deg);
        let mut pts = Points(7);
        let mut inside = 0;
        for _ in 0..20_000 {
            // A point of the unturned grid's box (widened), turned into the world.
            let q = pts.in_box(lo - 0.1, hi + 0.1);
            let p = (r * q.as_dvec3()).as_vec3();
            let (a, b) = (grid.lookup(p), plain.lookup(q));
            // Both index maps are f32 (the turned one a full matrix): the index
            // points differ by a few ulp of coordinates below ~40 voxels, 1e-5
            // voxel, so values by at most 1e-5 of a voxel-to-voxel step; 1e-4 of
            // the largest value is ten times that.
            assert!((a - b).abs() <= 1e-4 * max, "{deg:?}: {a} at {p} vs {b} at {q}");
            inside += (b > 0.01 * max) as u32;
        }
        assert!(inside > 1000, "{deg:?}: only {inside} points inside the plume");
    }
}

/// A column of density 1 along +z: 4 x 4 x 32 voxels from index (0, 0, 0), voxel
/// size 0.1, written as a Blender cache would be (Z up).
fn column_file(dir: &Path) -> String {
    use volscope::vdb::write::{DenseVoxels, GridToWrite, WriteOptions, sparse_from_dense, write_vdb};
    let dims = UVec3::new(4, 4, 32);
    let dense = DenseVoxels { origin: IVec3::ZERO, dims, values: vec![1.0f32; (dims.x * dims.y * dims.z) as usize] };
    let tree = sparse_from_dense(&dense, 0.0, None).unwrap();
    let map =
        volscope::vdb::IndexToWorld { scale: DVec3::splat(0.1), translation: DVec3::ZERO, map_type: "UniformScaleMap" };
    let path = dir.join("column.vdb");
    write_vdb(&path, &[GridToWrite::fog_volume("density", map, tree)], WriteOptions::default()).unwrap();
    path.display().to_string()
}

/// The centre of mass of a grid's lookups on a lattice over its world box.
fn centre_of_mass(g: &SparseGrid) -> Vec3 {
    let (lo, hi) = g.world_bounds().unwrap();
    let n = 40;
    let (mut sum, mut mass) = (Vec3::ZERO, 0.0f32);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = lo + (hi - lo) * (Vec3::new(i as f32, j as f32, k as f32) + 0.5) / n as f32;
                let d = g.lookup(p);
                sum += d * p;
                mass += d;
            }
        }
    }
    sum / mass
}

#[test]
fn up_z_stands_a_column_along_z_upright() {
    let dir = crate::common::temp_dir("vdb-rotate-column");
    let path = column_file(&dir);
    let grid = |up| load(&desc(&path, up, None), &AssetSource::Dir(dir.clone())).unwrap().grid;
    // As the file has it: long along z, centre of mass at z = 1.55 (voxels 0..31).
    let (lo, hi) = grid(UpAxis::Y).world_bounds().unwrap();
    let size = hi - lo;
    assert!(size.z > 4.0 * size.y && size.z > 4.0 * size.x, "{size}");
    // Z up: long along +y, the same height above the origin, (x, y, z) -> (x, z, -y).
    let g = grid(UpAxis::Z);
    let (lo, hi) = g.world_bounds().unwrap();
    let size = hi - lo;
    assert!(size.y > 4.0 * size.x && size.y > 4.0 * size.z, "{size}");
    assert!((lo.y - -0.1).abs() < 1e-6 && (hi.y - 3.2).abs() < 1e-6, "{lo} .. {hi}");
    assert!((lo.z - -0.4).abs() < 1e-6 && (hi.z - 0.1).abs() < 1e-6, "{lo} .. {hi}: file +y is world -z");
    let c = centre_of_mass(&g);
    assert!((c.y - 1.55).abs() < 0.05 && (c.x - 0.15).abs() < 0.05 && (c.z + 0.15).abs() < 0.05, "{c}");
}

#[test]
fn a_zero_turn_changes_no_bit() {
    let shift =
        TransformDesc { scale: volscope::scene::Rgb([0.5, 0.7, 0.3]), translate: [0.1, -0.2, 0.3], rotate: [0.0; 3] };
    for (a, b) in
        [(None, turned([0.0; 3])), (Some(shift.clone()), Some(TransformDesc { rotate: [0.0, 360.0, -720.0], ..shift }))]
    {
        let (ga, gb) = (plume(UpAxis::Y, a).grid, plume(UpAxis::Y, b).grid);
        // SparseGrid's equality covers the f32 world-to-index matrix and offset.
        assert_eq!(ga, gb);
        assert!(ga.placement().is_diagonal());
    }
    // And the render: the same scene text with and without a zero `rotate`.
    let scene = |rotate: &str| {
        let d = format!(
            "medium.density={{ kind = \"vdb\", path = \"{}/plume.vdb\", transform = {{ scale = 0.5{rotate} }} }}",
            assets().display()
        );
        crate::common::scene("", &[&d, "render.steps=24", "render.bake_light=0", "render.light_steps=4"])
    };
    let a = crate::common::render(scene(""), 24, 24, 1);
    let b = crate::common::render(scene(", rotate = [0, 0, 0]"), 24, 24, 1);
    assert!(a.pixels.iter().any(|p| p.x > 0.0));
    assert_eq!(a.pixels, b.pixels);
}

#[test]
fn a_quarter_turn_about_x_is_the_z_up_turn() {
    let z_up = plume(UpAxis::Z, None).grid;
    // up = "z" is rotate = [-90, 0, 0], bit for bit (quarter turns are exact).
    assert_eq!(*plume(UpAxis::Y, turned([-90.0, 0.0, 0.0])).grid, *z_up);
    // rotate = [90, 0, 0] undoes it: no turn at all, bit for bit.
    let undone = plume(UpAxis::Z, turned([90.0, 0.0, 0.0])).grid;
    assert_eq!(*undone, *plume(UpAxis::Y, None).grid);
    assert!(!z_up.placement().is_diagonal() && undone.placement().is_diagonal());
    // (x, y, z) -> (x, z, -y): the turned grid at (x, z, -y) is the file's at (x, y, z).
    let plain = plume(UpAxis::Y, None).grid;
    let (lo, hi) = plain.world_bounds().unwrap();
    let mut pts = Points(3);
    for _ in 0..2000 {
        let q = pts.in_box(lo, hi);
        assert_eq!(z_up.lookup(Vec3::new(q.x, q.z, -q.y)), plain.lookup(q), "at {q}");
    }
}

#[test]
fn bounds_of_a_turned_grid_hold_every_lookup() {
    for deg in [[30.0, 0.0, 0.0], [30.0, 20.0, -10.0]] {
        let g = plume(UpAxis::Y, turned(deg)).grid;
        let (lo, hi) = g.world_bounds().unwrap();
        let (wide_lo, wide_hi) = (lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo));
        let mut pts = Points(11);
        let mut hits = 0;
        for _ in 0..100_000 {
            let p = pts.in_box(wide_lo, wide_hi);
            if g.lookup(p) != g.background() {
                hits += 1;
                assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "{deg:?}: {p} outside the world box {lo} .. {hi}");
            }
        }
        assert!(hits > 500, "{deg:?}: {hits} lookups inside");
        // The majorant's bounds: cubes of several sizes anywhere in the box.
        for _ in 0..300 {
            let c = pts.in_box(lo, hi);
            let h = Vec3::splat(0.02 + 0.3 * pts.next());
            let [max, min] = g.bounds_in(c - h, c + h);
            for _ in 0..20 {
                let p = pts.in_box(c - h, c + h);
                let v = g.lookup(p);
                assert!(v <= max && v >= min, "{deg:?}: {v} at {p} outside [{min}, {max}] of {c} +- {h}");
            }
        }
    }
}

#[test]
fn the_emission_grid_turns_with_the_density() {
    let text = format!(
        "[medium]\ndensity = {{ kind = \"vdb\", path = \"{}/plume.vdb\", up = \"z\", transform = {{ rotate = [10, 20, 30] }}, fit = true }}\n\
         emission = {{ kind = \"blackbody\", grid = \"density\" }}\n",
        assets().display()
    );
    let s = crate::common::scene(&text, &[]);
    let volscope::density::Density::Sparse(d) = &s.medium.density else { panic!("a sparse density") };
    let e = s.medium.emission.as_ref().and_then(|e| e.grid()).expect("an emission grid");
    // The same grid of the same file: placed alike, it is the same map.
    assert!((d.placement().linear - e.placement().linear).abs().to_cols_array().iter().all(|v| *v < 1e-12));
    assert!((d.placement().offset - e.placement().offset).abs().max_element() < 1e-12);
}

/// The build's error for `density` (a TOML table) as text.
fn build_error(density: &str, overrides: &[&str]) -> String {
    let text = format!("[medium]\ndensity = {density}\n");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match volscope::scene::load::parse_scene_with_overrides(&text, "test", &o) {
        Err(e) => e.to_string(),
        Ok(s) => match RenderScene::build(&s, &AssetSource::Dir(assets())) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{density} {overrides:?} was accepted"),
        },
    }
}

#[test]
fn rotations_that_are_not_numbers_and_unknown_up_axes_are_refused() {
    for bad in ["nan", "inf", "-inf"] {
        let e = build_error(
            &format!("{{ kind = \"vdb\", path = \"plume.vdb\", transform = {{ rotate = [0, {bad}, 0] }} }}"),
            &[],
        );
        assert!(e.contains("medium.density.transform.rotate"), "{e}");
        assert!(e.to_lowercase().contains(bad.trim_start_matches('-')), "{e}");
    }
    let e = build_error("{ kind = \"vdb\", path = \"plume.vdb\" }", &["medium.density.up=x"]);
    assert!(e.contains("medium.density.up=x") && e.contains("`y` or `z`"), "{e}");
    let e = build_error("{ kind = \"vdb\", path = \"plume.vdb\", up = \"X\" }", &[]);
    assert!(e.contains("up = \"X\"") && e.contains("`y` or `z`"), "{e}");
    // The good ones build.
    let s = volscope::scene::load::parse_scene_with_overrides(
        "[medium]\ndensity = { kind = \"vdb\", path = \"plume.vdb\", up = \"z\", transform = { rotate = [1, 2, 3] } }\n",
        "test",
        &[],
    )
    .unwrap();
    let _ = Arc::new(RenderScene::build(&s, &AssetSource::Dir(assets())).unwrap());
}

#[test]
fn an_unturned_grid_keeps_the_per_axis_index_map() {
    // What lookups used before placements were affine: index = p * (1 / scale)
    // + (-translation / scale), per axis: the reciprocal in f32 of the f32
    // scale, the offset in f64 rounded to f32.
    for name in ["plume.vdb", "blob_float.vdb", "nonuniform_scale.vdb", "tiles.vdb"] {
        let file = volscope::vdb::VdbFile::open(&assets().join(name)).unwrap();
        let g = file.read_grid(&file.choose(None).unwrap().0.name.clone()).unwrap();
        let t = g.transform;
        let d = load(&desc(name, UpAxis::Y, None), &AssetSource::Dir(assets())).unwrap().grid;
        let (m, offset) = d.index_from_world();
        assert_eq!(m, glam::Mat3::from_diagonal(1.0 / t.scale.as_vec3()), "{name}");
        assert_eq!(offset, (-t.translation / t.scale).as_vec3(), "{name}");
        let (inv, off) = (1.0 / t.scale.as_vec3(), (-t.translation / t.scale).as_vec3());
        let mut pts = Points(5);
        for _ in 0..10_000 {
            let p = pts.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            assert_eq!(
                d.index_of(p).to_array().map(f32::to_bits),
                (p * inv + off).to_array().map(f32::to_bits),
                "{name} at {p}"
            );
        }
        let (lo, hi) = d.active_index_bounds().unwrap();
        let (a, b) = (t.index_to_world(lo.as_dvec3() - 1.0), t.index_to_world(hi.as_dvec3() + 1.0));
        assert_eq!(d.world_bounds().unwrap(), (a.min(b).as_vec3(), a.max(b).as_vec3()), "{name}");
    }
}
