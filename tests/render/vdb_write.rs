//! The OpenVDB writer (`volscope::vdb::write`): what it writes reads back
//! exactly through volscope's reader and through OpenVDB's own (pyopenvdb,
//! ignored without it), it never overwrites unless asked, and a failed write
//! leaves nothing behind.
//!
//! The grids are a smoke-like frame as `volscope simulate` writes one: a float
//! `density` (a noisy blob in a 40 x 30 x 20 box, most of it empty), a float
//! `temperature` (kelvin, where there is smoke) and a vec3 `velocity` (active
//! where the density is), placed by a cell-centred transform.

use crate::vdb::{Json, asset};
use glam::{DVec3, IVec3, UVec3};
use std::path::{Path, PathBuf};
use volscope::vdb::write::{
    DenseVoxels, GridToWrite, GridValues, VdbWriteError, WriteCompression, WriteOptions, cell_centred_transform,
    encode_vdb, sparse_from_dense, write_vdb,
};
use volscope::vdb::{GridClass, Tree, VdbFile, VectorType};

const DIMS: UVec3 = UVec3::new(40, 30, 20);
const ORIGIN: IVec3 = IVec3::new(-12, 0, 3);

/// A hash in [0, 1) of a voxel (deterministic noise).
fn hash01(p: IVec3) -> f32 {
    let mut h = (p.x as u32).wrapping_mul(0x8da6_b343)
        ^ (p.y as u32).wrapping_mul(0xd816_3841)
        ^ (p.z as u32).wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// The frame's dense fields: density, temperature, velocity, and the density's
/// activity (non-zero).
fn frame() -> (DenseVoxels<f32>, DenseVoxels<f32>, DenseVoxels<[f32; 3]>, Vec<bool>) {
    let n = (DIMS.x * DIMS.y * DIMS.z) as usize;
    let (mut d, mut t, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for z in 0..DIMS.z as i32 {
        for y in 0..DIMS.y as i32 {
            for x in 0..DIMS.x as i32 {
                let p = IVec3::new(x, y, z);
                let r = (p.as_vec3() - glam::Vec3::new(15.0, 12.0, 10.0)) / glam::Vec3::new(10.0, 9.0, 7.0);
                let blob = (1.0 - r.length_squared()).max(0.0);
                let dens = if blob > 0.0 { blob * (0.5 + hash01(p)) } else { 0.0 };
                d.push(dens);
                t.push(if dens > 0.0 { 300.0 + 1500.0 * dens } else { 0.0 });
                v.push([0.1 * r.y, 1.0 + 0.5 * blob, -0.25 * r.x]);
            }
        }
    }
    let mask = d.iter().map(|&x| x > 0.0).collect();
    let dense = |values| DenseVoxels { origin: ORIGIN, dims: DIMS, values };
    (dense(d), dense(t), DenseVoxels { origin: ORIGIN, dims: DIMS, values: v }, mask)
}

/// The three grids of a frame in a 2 x 1.5 x 1 box at (-1, 0, -0.5).
fn grids() -> Vec<GridToWrite> {
    let (d, t, v, mask) = frame();
    let xf = cell_centred_transform(DVec3::new(-1.0, 0.0, -0.5), DVec3::new(1.0, 1.5, 0.5), DIMS);
    // The box's first cell is index ORIGIN: shift the map so that it is.
    let xf = volscope::vdb::IndexToWorld { translation: xf.translation - ORIGIN.as_dvec3() * xf.scale, ..xf };
    vec![
        GridToWrite::fog_volume("density", xf, sparse_from_dense(&d, 0.0, None).unwrap()),
        GridToWrite::fog_volume("temperature", xf, sparse_from_dense(&t, 0.0, None).unwrap()),
        GridToWrite::velocity("velocity", xf, sparse_from_dense(&v, [0.0; 3], Some(&mask)).unwrap()),
    ]
}

/// A fresh empty directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("volscope-vdb-write-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<_> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn assert_reads_back(path: &Path, grids: &[GridToWrite]) {
    let f = VdbFile::open(path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.format_version, 224);
    let names: Vec<_> = f.grids().iter().map(|g| (g.name.as_str(), g.type_name.as_str())).collect();
    assert_eq!(
        names,
        [("density", "Tree_float_5_4_3"), ("temperature", "Tree_float_5_4_3"), ("velocity", "Tree_vec3s_5_4_3")]
    );
    for g in grids {
        match &g.values {
            GridValues::Scalar(tree) => {
                let r = f.read_grid(&g.name).unwrap();
                assert_eq!(r.transform, g.transform, "{}", g.name);
                assert_eq!(&r.tree, tree, "{}: the tree read back differs", g.name);
            }
            GridValues::Vec3(tree) => {
                let r = f.read_vec3_grid(&g.name).unwrap();
                assert_eq!(r.transform, g.transform);
                assert_eq!(
                    (r.class, r.vector_type, r.staggered),
                    (GridClass::Unknown, VectorType::ContravariantRelative, false)
                );
                assert_eq!(&r.tree, tree, "{}: the tree read back differs", g.name);
            }
        }
    }
}

#[test]
fn a_frame_reads_back_exactly_through_our_reader_in_both_compressions() {
    let dir = scratch("roundtrip");
    let grids = grids();
    let GridValues::Scalar(density) = &grids[0].values else { unreachable!() };
    // Sparse: the blob fills ~11 % of the box; leaves hold only where it is.
    let (_, _, _, mask) = frame();
    let active = mask.iter().filter(|&&m| m).count() as u64;
    assert_eq!(density.active_voxel_count(), active);
    assert!(density.leaves.len() < 60, "{} leaves for {active} voxels", density.leaves.len());
    for (c, name) in [(WriteCompression::None, "raw.vdb"), (WriteCompression::Zlib, "zip.vdb")] {
        let path = dir.join(name);
        write_vdb(&path, &grids, WriteOptions { compression: c, overwrite: false }).unwrap();
        assert_reads_back(&path, &grids);
        let f = VdbFile::open(&path).unwrap();
        let r = f.read_grid("density").unwrap();
        assert_eq!(r.compression.zip, c == WriteCompression::Zlib);
        assert!(r.compression.active_mask && !r.compression.blosc);
        // Voxel (i, j, k) of the box has its centre at the cell centre.
        let w = r.transform.index_to_world((ORIGIN + IVec3::new(39, 0, 19)).as_dvec3());
        assert!((w - DVec3::new(1.0 - 0.025, 0.025, 0.5 - 0.025)).abs().max_element() < 1e-12, "{w}");
    }
    assert_eq!(entries(&dir), ["raw.vdb", "zip.vdb"], "temporary files left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fixture_trees_write_and_read_back_equal() {
    for (file, grid) in
        [("blob_float.vdb", "density"), ("plume.vdb", "temperature"), ("nonuniform_scale.vdb", "density")]
    {
        let g = VdbFile::open(&asset(file)).unwrap().read_grid(grid).unwrap();
        let w = GridToWrite::fog_volume(grid, g.transform, g.tree.clone());
        let bytes = encode_vdb(&[w], WriteCompression::Zlib).unwrap();
        let r = VdbFile::from_bytes(bytes).unwrap().read_grid(grid).unwrap();
        assert_eq!((r.transform, &r.tree), (g.transform, &g.tree), "{file}");
    }
    let v = VdbFile::open(&asset("velocity.vdb")).unwrap().read_vec3_grid("vel_centred").unwrap();
    // Inactive voxels are written as the background: clear the fixture's one
    // inactive non-background voxel before comparing.
    let mut tree: Tree<[f32; 3]> = v.tree.clone();
    for l in &mut tree.leaves {
        for n in 0..512 {
            if l.mask[n / 64] >> (n % 64) & 1 == 0 {
                l.values[n] = tree.background;
            }
        }
    }
    let w = GridToWrite { class: GridClass::Staggered, ..GridToWrite::velocity("v", v.transform, tree.clone()) };
    let r =
        VdbFile::from_bytes(encode_vdb(&[w], WriteCompression::None).unwrap()).unwrap().read_vec3_grid("v").unwrap();
    assert_eq!((r.transform, &r.tree, r.staggered), (v.transform, &tree, true));
}

#[test]
fn refuses_to_overwrite_unless_asked() {
    let dir = scratch("overwrite");
    let path = dir.join("frame_0001.vdb");
    let grids = grids();
    write_vdb(&path, &grids[..1], WriteOptions::default()).unwrap();
    let first = std::fs::read(&path).unwrap();
    let e = write_vdb(&path, &grids, WriteOptions::default()).unwrap_err();
    assert!(matches!(&e, VdbWriteError::Exists { path: p } if *p == path), "{e}");
    assert!(e.to_string().contains("frame_0001.vdb"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), first, "the existing file changed");
    write_vdb(&path, &grids, WriteOptions { overwrite: true, ..Default::default() }).unwrap();
    assert_eq!(VdbFile::open(&path).unwrap().grids().len(), 3);
    assert_eq!(entries(&dir), ["frame_0001.vdb"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let dir = scratch("failed");
    let grids = grids();
    // 1. The move into place fails after the temporary file was written: the
    //    target is a non-empty directory.
    let target = dir.join("busy.vdb");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), b"x").unwrap();
    let e = write_vdb(&target, &grids, WriteOptions { overwrite: true, ..Default::default() }).unwrap_err();
    assert!(matches!(e, VdbWriteError::Io { .. }), "{e}");
    assert_eq!(entries(&dir), ["busy.vdb"], "a temporary file was left behind");
    // 2. Bad grids: refused before anything is created.
    let mut bad = grids.clone();
    bad[1].name = "density".into();
    assert!(matches!(
        write_vdb(&dir.join("dup.vdb"), &bad, WriteOptions::default()),
        Err(VdbWriteError::BadName { .. })
    ));
    let mut nan = grids.clone();
    if let GridValues::Scalar(t) = &mut nan[0].values {
        let l = &mut t.leaves[0];
        let n = (0..512).find(|&n| l.mask[n / 64] >> (n % 64) & 1 == 1).unwrap();
        l.values[n] = f32::NAN;
    }
    let e = write_vdb(&dir.join("nan.vdb"), &nan, WriteOptions::default()).unwrap_err();
    assert!(matches!(&e, VdbWriteError::NonFinite { grid, .. } if grid == "density"), "{e}");
    assert_eq!(entries(&dir), ["busy.vdb"]);
    // 3. A directory without write permission (a root user writes anyway: then
    //    the file must be whole).
    let ro = dir.join("ro");
    std::fs::create_dir(&ro).unwrap();
    let mut perm = std::fs::metadata(&ro).unwrap().permissions();
    perm.set_readonly(true);
    std::fs::set_permissions(&ro, perm.clone()).unwrap();
    match write_vdb(&ro.join("f.vdb"), &grids, WriteOptions::default()) {
        Err(e) => {
            assert!(matches!(e, VdbWriteError::Io { .. }), "{e}");
            assert!(entries(&ro).is_empty(), "{:?}", entries(&ro));
        }
        Ok(()) => {
            assert_reads_back(&ro.join("f.vdb"), &grids);
            assert_eq!(entries(&ro), ["f.vdb"]);
        }
    }
    #[allow(clippy::permissions_set_readonly_false)]
    perm.set_readonly(false);
    std::fs::set_permissions(&ro, perm).unwrap();
    // 4. A directory that does not exist.
    let e = write_vdb(&dir.join("no/such/dir/f.vdb"), &grids, WriteOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no/such/dir"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Reads a file with OpenVDB (pyopenvdb) and prints, per grid, what OpenVDB
/// reports: type, class, vector type, counts, bounds, map, and per probe voxel
/// its world position, value and state.
const PY_CHECK: &str = r#"
import json, sys
import pyopenvdb as vdb
path, probes = sys.argv[1], json.loads(sys.argv[2])
grids, meta = vdb.readAll(path)
out = {"file_metadata": {k: str(v) for k, v in meta.items()}, "grids": []}
for g in grids:
    acc = g.getAccessor()
    lo, hi = g.evalActiveVoxelBoundingBox()
    out["grids"].append({
        "name": g.name, "valueTypeName": g.valueTypeName, "gridClass": g.gridClass,
        "vectorType": g.vectorType if g.valueTypeName.startswith("vec3") else None,
        "activeVoxelCount": g.activeVoxelCount(), "leafCount": g.leafCount(),
        "bbox": [list(lo), list(hi)], "background": g.background,
        "mapType": g.transform.typeName,
        "meta": {k: (list(v) if isinstance(v, tuple) else v) for k, v in g.metadata.items()
                 if k in ("file_bbox_min", "file_bbox_max", "file_voxel_count", "file_compression", "name")},
        "probes": [{"world": list(g.transform.indexToWorld(tuple(p))),
                    "value": acc.probeValue(tuple(p))[0], "active": acc.probeValue(tuple(p))[1]} for p in probes],
    })
print(json.dumps(out))
"#;

/// A voxel's value (components) and state, by index.
type Lookup = Box<dyn Fn(IVec3) -> ([f32; 3], bool)>;

fn components(j: &Json) -> [f32; 3] {
    match j {
        Json::Arr(a) => [a[0].num() as f32, a[1].num() as f32, a[2].num() as f32],
        v => [v.num() as f32, 0.0, 0.0],
    }
}

#[test]
#[ignore = "needs python3-openvdb (apt; CI installs it)"]
fn openvdb_reads_what_we_write() {
    let dir = scratch("openvdb");
    let grids = grids();
    // Probes: every 7th voxel in x, 5th in y, 3rd in z (252), and 3 outside the box.
    let mut probes: Vec<IVec3> = Vec::new();
    for z in (0..DIMS.z as i32).step_by(3) {
        for y in (0..DIMS.y as i32).step_by(5) {
            for x in (0..DIMS.x as i32).step_by(7) {
                probes.push(ORIGIN + IVec3::new(x, y, z));
            }
        }
    }
    probes.extend([IVec3::new(-100, 5, 5), IVec3::new(0, -1, 0), ORIGIN + DIMS.as_ivec3()]);
    let probe_json =
        format!("[{}]", probes.iter().map(|p| format!("[{},{},{}]", p.x, p.y, p.z)).collect::<Vec<_>>().join(","));
    for c in [WriteCompression::None, WriteCompression::Zlib] {
        let path = dir.join(format!("{c:?}.vdb"));
        write_vdb(&path, &grids, WriteOptions { compression: c, overwrite: false }).unwrap();
        let out = std::process::Command::new("/usr/bin/python3")
            .arg("-c")
            .arg(PY_CHECK)
            .arg(&path)
            .arg(&probe_json)
            .output()
            .unwrap_or_else(|e| panic!("cannot run /usr/bin/python3 (install python3-openvdb): {e}"));
        assert!(
            out.status.success(),
            "OpenVDB could not read {} (is python3-openvdb installed?): {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let j = Json::parse(String::from_utf8(out.stdout).unwrap().trim());
        assert_eq!(j.get("file_metadata").get("creator").str(), "volscope");
        let ours = VdbFile::open(&path).unwrap();
        let seen = j.get("grids").arr();
        assert_eq!(seen.len(), grids.len());
        for (g, o) in grids.iter().zip(seen) {
            let name = g.name.as_str();
            assert_eq!(o.get("name").str(), name);
            assert_eq!(o.get("gridClass").str(), g.class.name(), "{name}");
            assert_eq!(o.get("mapType").str(), g.transform.map_type, "{name}");
            let (count, bounds, leaves, lookup): (u64, _, usize, Lookup) = match &g.values {
                GridValues::Scalar(t) => {
                    assert_eq!(o.get("valueTypeName").str(), "float");
                    let r = ours.read_grid(name).unwrap();
                    (
                        t.active_voxel_count(),
                        t.active_index_bounds(),
                        t.leaves.len(),
                        Box::new(move |p| probe(&r.tree, p)),
                    )
                }
                GridValues::Vec3(t) => {
                    assert_eq!(o.get("valueTypeName").str(), "vec3s");
                    assert_eq!(o.get("vectorType").str(), "contravariant relative");
                    let r = ours.read_vec3_grid(name).unwrap();
                    (
                        t.active_voxel_count(),
                        t.active_index_bounds(),
                        t.leaves.len(),
                        Box::new(move |p| probe(&r.tree, p)),
                    )
                }
            };
            assert_eq!(o.get("activeVoxelCount").int() as u64, count, "{name}");
            assert_eq!(o.get("leafCount").int() as usize, leaves, "{name}");
            let bb = o.get("bbox").arr();
            assert_eq!(Some((bb[0].ivec3(), bb[1].ivec3())), bounds, "{name}");
            // The metadata we wrote, as OpenVDB reads it, agrees with OpenVDB's own figures.
            let meta = o.get("meta");
            assert_eq!(meta.get("name").str(), name);
            assert_eq!(meta.get("file_voxel_count").int() as u64, count, "{name}");
            assert_eq!(
                (meta.get("file_bbox_min").ivec3(), meta.get("file_bbox_max").ivec3()),
                (bb[0].ivec3(), bb[1].ivec3())
            );
            let compression = if c == WriteCompression::Zlib { "zip + active values" } else { "active values" };
            assert_eq!(meta.get("file_compression").str(), compression, "{name}");
            for (p, op) in probes.iter().zip(o.get("probes").arr()) {
                let world = g.transform.index_to_world(p.as_dvec3());
                assert!((op.get("world").dvec3() - world).abs().max_element() < 1e-12, "{name} {p}: {world}");
                let (v, active) = lookup(*p);
                let ov = components(op.get("value"));
                assert_eq!((ov, op.get("active").bool()), (v, active), "{name} at {p}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The value and state of voxel `p` of a leaf tree (background outside leaves).
pub(crate) fn probe<T: volscope::vdb::VoxelValue>(t: &Tree<T>, p: IVec3) -> ([f32; 3], bool) {
    for l in &t.leaves {
        let d = p - l.origin;
        if d.cmpge(IVec3::ZERO).all() && d.cmplt(IVec3::splat(8)).all() {
            let n = (d.x << 6 | d.y << 3 | d.z) as usize;
            return (l.values[n].components(), l.mask[n / 64] >> (n % 64) & 1 == 1);
        }
    }
    (t.background.components(), false)
}

/// A smoke-like density on an n^3 box: a blob with per-voxel noise of relative
/// amplitude `noise` (0: smooth; 1: +-50 %), zero outside a sphere of radius
/// `radius` (cells), so `1 - (4/3) pi r^3 / n^3` of it is empty.
fn smoke_density(n: u32, radius: f32, noise: f32) -> DenseVoxels<f32> {
    let c = n as f32 / 2.0;
    let mut values = Vec::with_capacity((n * n * n) as usize);
    for z in 0..n as i32 {
        for y in 0..n as i32 {
            for x in 0..n as i32 {
                let p = IVec3::new(x, y, z);
                let r2 = (p.as_vec3() - glam::Vec3::splat(c)).length_squared() / (radius * radius);
                values.push(if r2 < 1.0 { (1.0 - r2) * (1.0 + noise * (hash01(p) - 0.5)) } else { 0.0 });
            }
        }
    }
    DenseVoxels { origin: IVec3::ZERO, dims: UVec3::splat(n), values }
}

/// Figures for docs/vdb.md: bytes and milliseconds to build the sparse tree
/// and encode it, raw and zlib, alternating (median of 5), for a 64^3 blob
/// (about half empty) and a 128^3 smoke-like field 90 % empty, each smooth and
/// with per-voxel noise (the worst case for zlib). Run with
/// `cargo test --test render vdb_write::write_figures -- --ignored --nocapture`
/// (the test profile is opt-level 2).
#[test]
#[ignore = "prints figures; not a check"]
fn write_figures() {
    // radius 0.49 n: a sphere of 50 % of the box; 0.2879 n: 10 % of it.
    for (n, radius_frac, noise) in [(64u32, 0.49f32, 0.0), (64, 0.49, 1.0), (128, 0.2879, 0.0), (128, 0.2879, 1.0)] {
        let dense = smoke_density(n, radius_frac * n as f32, noise);
        let empty = dense.values.iter().filter(|&&v| v == 0.0).count() as f64 / dense.values.len() as f64;
        let xf = cell_centred_transform(DVec3::splat(-1.0), DVec3::splat(1.0), UVec3::splat(n));
        let mut times: [Vec<f64>; 3] = Default::default();
        let mut sizes = [0usize; 2];
        for _ in 0..5 {
            let t0 = std::time::Instant::now();
            let tree = sparse_from_dense(&dense, 0.0, None).unwrap();
            times[0].push(t0.elapsed().as_secs_f64() * 1e3);
            let g = [GridToWrite::fog_volume("density", xf, tree)];
            for (i, c) in [WriteCompression::None, WriteCompression::Zlib].into_iter().enumerate() {
                let t = std::time::Instant::now();
                sizes[i] = encode_vdb(&g, c).unwrap().len();
                times[1 + i].push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(|a, b| a.total_cmp(b));
            v[v.len() / 2]
        };
        let [mut s, mut r, mut z] = times;
        println!(
            "{n}^3, noise {noise}, {:.1} % empty: sparse tree {:.1} ms; raw {:.3} MB encode {:.1} ms; zlib {:.3} MB encode {:.1} ms; dense f32 {:.3} MB",
            100.0 * empty,
            med(&mut s),
            sizes[0] as f64 / 1e6,
            med(&mut r),
            sizes[1] as f64 / 1e6,
            med(&mut z),
            dense.values.len() as f64 * 4.0 / 1e6
        );
    }
}
