//! Reading vec3 grids (`VdbFile::read_vec3_grid`) against `assets/vdb/velocity.vdb`,
//! which pyopenvdb wrote (see `make_fixtures.py`, `write_vector_fixtures`):
//! a cell-centred float grid and a staggered half grid with the same values,
//! checked against the formula the script used and against OpenVDB's probes in
//! `manifest.json` ("vector_fixtures"); and the scalar path still refusing them.

use crate::vdb::{asset, manifest};
use glam::{DVec3, IVec3};
use volscope::vdb::{GridClass, ValueKind, VdbError, VdbFile, VdbVec3Grid, VectorType};

/// The fixture's values (make_fixtures.py: VEC_ORIGIN, VEC_DIMS, vec_value).
const ORIGIN: IVec3 = IVec3::new(6, 2, 6);
const DIMS: IVec3 = IVec3::new(5, 4, 3);

fn vec_value(a: i32, b: i32, c: i32) -> [f32; 3] {
    if (a, b, c) == (1, 1, 1) {
        return [0.0; 3];
    }
    let (a, b, c) = (a as f64, b as f64, c as f64);
    [(0.5 + a - 0.25 * b) as f32, (-1.0 + 0.125 * c * c) as f32, (0.75 * a * b - c) as f32]
}

/// The value OpenVDB's accessor returns at `p` (leaf values, else the background).
fn value_at(g: &VdbVec3Grid, p: IVec3) -> ([f32; 3], bool) {
    crate::vdb_write::probe(&g.tree, p)
}

fn open_velocity() -> VdbFile {
    VdbFile::open(&asset("velocity.vdb")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn vec3_grids_read_with_class_vector_type_values_and_transform() {
    let f = open_velocity();
    let m = manifest();
    let entry = m.get("vector_fixtures").get("velocity.vdb");
    assert_eq!(std::fs::read(asset("velocity.vdb")).unwrap().len() as i64, entry.get("bytes").int());
    let expect = [
        ("vel_centred", ValueKind::Float, GridClass::Unknown, VectorType::ContravariantRelative, false),
        ("vel_staggered_half", ValueKind::Half, GridClass::Staggered, VectorType::Invariant, true),
    ];
    for (e, (name, kind, class, vt, staggered)) in entry.get("grids").arr().iter().zip(expect) {
        assert_eq!(e.get("name").str(), name);
        let info = f.grids().iter().find(|g| g.name == name).unwrap();
        assert_eq!((info.type_name.as_str(), info.kind), (e.get("type").str(), ValueKind::Other));
        assert_eq!(info.vec3_kind(), Some(kind));
        let g = f.read_vec3_grid(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((g.kind, g.class, g.vector_type, g.staggered), (kind, class, vt, staggered), "{name}");
        assert_eq!(g.class.name(), e.get("gridClass").str());
        assert_eq!(g.vector_type.name(), e.get("vectorType").str());
        assert_eq!(g.tree.background, [0.0; 3]);
        assert_eq!(g.tree.active_voxel_count() as i64, e.get("activeVoxelCount").int(), "{name}");
        assert_eq!(g.tree.leaves.len() as i64, e.get("leafCount").int(), "{name}");
        let bb = e.get("evalActiveVoxelBoundingBox").arr();
        assert_eq!(g.tree.active_index_bounds(), Some((bb[0].ivec3(), bb[1].ivec3())), "{name}");
        let t = e.get("transform");
        assert_eq!(g.transform.map_type, t.get("typeName").str());
        assert_eq!(g.transform.index_to_world(DVec3::ZERO), t.get("indexToWorld_000").dvec3());
        assert_eq!(g.transform.index_to_world(DVec3::ONE), t.get("indexToWorld_111").dvec3());
        // Every voxel of the block, exactly (the values are exact in half too).
        for a in 0..DIMS.x {
            for b in 0..DIMS.y {
                for c in 0..DIMS.z {
                    let p = ORIGIN + IVec3::new(a, b, c);
                    assert_eq!(value_at(&g, p), (vec_value(a, b, c), true), "{name} at {p}");
                }
            }
        }
        for probe in e.get("probes").arr() {
            let p = probe.get("ijk").ivec3();
            let v: Vec<f32> = probe.get("value").arr().iter().map(|x| x.num() as f32).collect();
            assert_eq!(value_at(&g, p), ([v[0], v[1], v[2]], probe.get("active").bool()), "{name} probe {p}");
        }
    }
}

#[test]
fn an_inactive_vector_value_is_restored_and_the_scalar_path_still_refuses_vectors() {
    let f = open_velocity();
    let g = f.read_vec3_grid("vel_centred").unwrap();
    assert_eq!(value_at(&g, IVec3::new(11, 2, 6)), ([9.0, -9.0, 4.5], false));
    let e = f.read_grid("vel_centred").unwrap_err();
    assert_eq!(e, VdbError::NotFloat { name: "vel_centred".into(), type_name: "Tree_vec3s_5_4_3".into() });
    assert!(e.to_string().contains("not a scalar float grid"), "{e}");
    assert!(matches!(f.choose(None), Err(VdbError::NoFloatGrid { .. })));
    // And a scalar grid asked for as a vector is refused, naming its type.
    let d = VdbFile::open(&asset("vector.vdb")).unwrap();
    let e = d.read_vec3_grid("density").unwrap_err();
    assert!(matches!(&e, VdbError::NotVec3 { type_name, .. } if type_name == "Tree_float_5_4_3"), "{e}");
    assert_eq!(d.read_vec3_grid("velocity").unwrap().tree.active_voxel_count(), 1);
}

#[test]
fn a_cut_vector_file_is_an_error_not_a_panic() {
    let bytes = std::fs::read(asset("velocity.vdb")).unwrap();
    for cut in (0..bytes.len()).step_by(97) {
        if let Ok(f) = VdbFile::from_bytes(bytes[..cut].to_vec()) {
            for g in f.grids().to_vec() {
                let r = f.read_vec3_grid(&g.name);
                assert!(!matches!(r, Err(VdbError::Internal(_))), "cut at {cut}: {r:?}");
            }
        }
    }
}
