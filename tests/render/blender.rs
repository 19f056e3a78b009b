//! A smoke cache written by Blender itself: `tests/fixtures/blender/fluid_data_0010.vdb`
//! .. `_0012.vdb`, three frames of a Mantaflow gas domain (48^3, fire and smoke,
//! Blosc, half floats) that Blender 3.4.1 baked with `make.py` beside them (see
//! the README there for the scene and what the files hold).
//!
//! 1. the reader lists frame 12's five grids in file order with their tree types,
//!    reads the four scalar ones with the active voxel counts, index bounds,
//!    transform, codec and probe values that OpenVDB's Python bindings
//!    (`python3-openvdb` 10.0, `probeValue` and `activeVoxelCount`) reported;
//! 2. the velocity reads as a staggered half vec3 grid with OpenVDB's values;
//! 3. the file opened alone (`grid_file_scene`) is the sequence 10 to 12 shown at
//!    frame 12, and builds;
//! 4. a render of that scene is finite and lit above its background.
//!
//! Orientation (Blender is Z-up) and grid roles are tested elsewhere.

use crate::vdb_write::probe as value_at;
use glam::{DVec3, IVec3};
use std::path::PathBuf;
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::grid_scene::{GridFormat, grid_file_scene};
use volscope::scene::DensityDesc;
use volscope::vdb::{GridClass, ValueKind, VdbFile, VectorType};
use volscope::{AssetSource, RenderScene};

fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blender")
}

fn frame_12() -> PathBuf {
    fixture_dir().join("fluid_data_0012.vdb")
}

fn open_frame_12() -> VdbFile {
    VdbFile::open(&frame_12()).unwrap_or_else(|e| panic!("{e}"))
}

/// Blender's voxel: the 2 m domain over `resolution_max = 48`, as the file's
/// `UniformScaleMap` stores it (a double of the f32 2/48).
const VOXEL: f64 = (2.0f32 / 48.0) as f64;

/// One probe: the voxel, OpenVDB's value there and whether it is active.
/// (f64: the halves' exact decimals, which f32 literals would round.)
type Probe = ([i32; 3], f64, bool);

/// A scalar grid of frame 12 as pyopenvdb reported it.
struct Expected {
    name: &'static str,
    active: u64,
    leaves: usize,
    bounds: ([i32; 3], [i32; 3]),
    probes: &'static [Probe],
}

/// Measured with `/usr/bin/python3` and Debian's python3-openvdb (OpenVDB 10.0):
/// `activeVoxelCount`, `leafCount`, `evalActiveVoxelBoundingBox` and
/// `getConstAccessor().probeValue(ijk)` on frame 12. The values are halves, so
/// equality is exact.
const SCALARS: [Expected; 3] = [
    Expected {
        name: "density",
        active: 4760,
        leaves: 32,
        bounds: ([14, 14, 5], [33, 33, 28]),
        probes: &[
            ([22, 22, 12], 0.98291015625, true), // the grid's maximum
            ([24, 24, 10], 0.88818359375, true),
            ([24, 24, 20], 0.89697265625, true),
            ([20, 26, 15], 0.00905609130859375, true),
            ([14, 14, 5], 0.0, false), // a corner of the bounds, inactive
            ([24, 24, 40], 0.0, false),
        ],
    },
    Expected {
        name: "temperature",
        active: 4760,
        leaves: 32,
        bounds: ([14, 14, 5], [33, 33, 28]),
        probes: &[
            ([22, 22, 12], 2.974609375, true), // the maximum: normalised, not kelvin
            ([24, 24, 10], 2.84765625, true),
            ([24, 24, 20], 2.806640625, true),
            ([20, 26, 15], 0.0171661376953125, true),
            ([24, 24, 40], 0.0, false),
        ],
    },
    Expected {
        name: "flame",
        active: 1924,
        leaves: 16,
        bounds: ([16, 16, 5], [31, 31, 28]),
        probes: &[
            ([21, 23, 12], 0.98095703125, true), // the grid's maximum
            ([22, 22, 12], 0.97802734375, true),
            ([24, 24, 10], 0.89794921875, true),
            ([24, 24, 20], 0.87060546875, true),
            ([20, 26, 15], 0.0, false),
        ],
    },
];

/// The velocity at some of the same voxels (pyopenvdb `probeValue`).
const VELOCITY_PROBES: [([i32; 3], [f64; 3], bool); 5] = [
    ([22, 22, 12], [3.482421875, 3.482421875, 31.515625], true),
    ([24, 24, 10], [-0.006320953369140625, -0.006320953369140625, 23.421875], true),
    ([23, 25, 21], [-1.6552734375, -0.368408203125, 67.3125], true), // the fastest voxel
    ([20, 26, 15], [4.00390625, -1.2314453125, 7.28125], true),
    ([24, 24, 40], [0.0, 0.0, 0.0], false),
];

fn check_transform(name: &str, t: &volscope::vdb::IndexToWorld) {
    assert_eq!(t.map_type, "UniformScaleMap", "{name}");
    assert_eq!((t.scale, t.translation), (DVec3::splat(VOXEL), DVec3::ZERO), "{name}: Blender writes no translation");
}

#[test]
fn blender_grids_read_with_openvdbs_counts_bounds_and_values() {
    let f = open_frame_12();
    assert_eq!((f.format_version, f.library_version), (224, (10, 0)));
    let listed: Vec<(&str, &str)> = f.grids().iter().map(|g| (g.name.as_str(), g.type_name.as_str())).collect();
    assert_eq!(
        listed,
        [
            ("velocity", "Tree_vec3s_5_4_3_HalfFloat"),
            ("density", "Tree_float_5_4_3_HalfFloat"),
            ("shadow", "Tree_float_5_4_3_HalfFloat"),
            ("temperature", "Tree_float_5_4_3_HalfFloat"),
            ("flame", "Tree_float_5_4_3_HalfFloat"),
        ]
    );
    for e in &SCALARS {
        let g = f.read_grid(e.name).unwrap_or_else(|err| panic!("{}: {err}", e.name));
        assert_eq!(g.kind, ValueKind::Half, "{}", e.name);
        assert!(g.compression.blosc && !g.compression.zip, "{}: {:?}", e.name, g.compression);
        check_transform(e.name, &g.transform);
        assert_eq!(g.tree.background, 0.0, "{}", e.name);
        assert_eq!(g.tree.active_voxel_count(), e.active, "{}", e.name);
        assert_eq!((g.tree.leaves.len(), g.tree.tiles.len()), (e.leaves, 0), "{}", e.name);
        let bounds = (IVec3::from(e.bounds.0), IVec3::from(e.bounds.1));
        assert_eq!(g.tree.active_index_bounds(), Some(bounds), "{}", e.name);
        for &(p, v, active) in e.probes {
            let (value, is_active) = value_at(&g.tree, IVec3::from(p));
            assert_eq!((f64::from(value[0]), is_active), (v, active), "{} at {p:?}", e.name);
        }
    }
    // Blender's light cache: no leaves, 216 active 8^3 tiles of -1 over the
    // whole 48^3 domain (pyopenvdb: 110,592 active voxels, min = max = -1).
    let shadow = f.read_grid("shadow").unwrap_or_else(|err| panic!("shadow: {err}"));
    check_transform("shadow", &shadow.transform);
    assert!(shadow.tree.leaves.is_empty());
    assert_eq!(shadow.tree.tiles.len(), 216);
    assert!(shadow.tree.tiles.iter().all(|t| t.log2 == 3 && t.active && t.value == -1.0), "{:?}", shadow.tree.tiles[0]);
    assert_eq!(shadow.tree.active_voxel_count(), 110_592);
    assert_eq!(shadow.tree.active_index_bounds(), Some((IVec3::ZERO, IVec3::splat(47))));
}

#[test]
fn blender_velocity_reads_as_a_staggered_half_vec3_grid() {
    let f = open_frame_12();
    let info = f.grids().iter().find(|g| g.name == "velocity").unwrap();
    assert_eq!((info.kind, info.vec3_kind()), (ValueKind::Other, Some(ValueKind::Half)));
    let g = f.read_vec3_grid("velocity").unwrap_or_else(|e| panic!("{e}"));
    // Blender writes class "staggered" and no vector_type (so OpenVDB's default).
    assert_eq!(
        (g.kind, g.class, g.vector_type, g.staggered),
        (ValueKind::Half, GridClass::Staggered, VectorType::Invariant, true)
    );
    assert!(g.compression.blosc && !g.compression.zip, "{:?}", g.compression);
    check_transform("velocity", &g.transform);
    assert_eq!(g.tree.background, [0.0; 3]);
    // pyopenvdb: 4,760 active voxels (the density's), 32 leaves, the density's bounds.
    assert_eq!((g.tree.active_voxel_count(), g.tree.leaves.len()), (4760, 32));
    assert_eq!(g.tree.active_index_bounds(), Some((IVec3::new(14, 14, 5), IVec3::new(33, 33, 28))));
    for (p, v, active) in VELOCITY_PROBES {
        let (value, is_active) = value_at(&g.tree, IVec3::from(p));
        assert_eq!((value.map(f64::from), is_active), (v, active), "velocity at {p:?}");
    }
    // The plume rises along +z (Blender's up): every probed active voxel moves up.
    assert!(VELOCITY_PROBES.iter().filter(|p| p.2).all(|p| value_at(&g.tree, IVec3::from(p.0)).0[2] > 5.0));
}

/// The scene `volscope view fluid_data_0012.vdb` opens, built.
fn opened_scene() -> (volscope::scene::Scene, RenderScene) {
    let scene = grid_file_scene(&frame_12(), GridFormat::Vdb).unwrap_or_else(|e| panic!("{e}"));
    let built = RenderScene::build(&scene, &AssetSource::Dir(fixture_dir())).unwrap_or_else(|e| panic!("{e}"));
    (scene, built)
}

#[test]
fn frame_12_opens_as_the_sequence_10_to_12_at_frame_12() {
    let (scene, built) = opened_scene();
    assert_eq!(scene.animation.frame, Some(12));
    let DensityDesc::Vdb(desc) = &scene.medium.density else { panic!("{:?}", scene.medium.density) };
    assert!(desc.path.ends_with("fluid_data_####.vdb"), "{}", desc.path);
    assert_eq!(desc.grid.as_deref(), Some("density"));
    let shown = built.shown_frame.as_ref().expect("a sequence");
    assert_eq!((shown.frame, shown.timeline.first, shown.timeline.last), (12, 10, 12));
    assert!(shown.timeline.missing.is_empty(), "{:?}", shown.timeline.missing);
    let report = built.density_report.as_deref().unwrap_or_default();
    assert!(report.starts_with("frame 12 of 10 to 12"), "{report}");
}

#[test]
fn a_render_of_frame_12_is_finite_and_lit() {
    let (scene, built) = opened_scene();
    let background = glam::Vec3::from(scene.background.0.map(|c| c as f32));
    let image = crate::common::render_on(Backend::Cpu, Arc::new(built), 32, 32, 1);
    assert!(image.pixels.iter().all(|p| p.is_finite()), "a non-finite pixel");
    // The lit smoke is far brighter than the background (0.03 .. 0.045): a
    // scene without its density would show the background everywhere.
    let brightest = image.pixels.iter().map(|p| p.max_element()).fold(0.0, f32::max);
    assert!(brightest > 0.1, "brightest pixel {brightest}");
    let lit = image.pixels.iter().filter(|p| (**p - background).max_element() > 0.02).count();
    assert!(lit >= 16, "{lit} of {} pixels lit above the background", image.pixels.len());
}

#[test]
fn frame_12_stands_upright_glows_from_its_flame_and_bakes_by_itself() {
    let (scene, built) = opened_scene();
    let DensityDesc::Vdb(desc) = &scene.medium.density else { panic!("{:?}", scene.medium.density) };
    // Blender's Z-up, told from its "shadow" grid, stood upright.
    assert_eq!(desc.up, volscope::scene::UpAxis::Z);
    // The plume rises along the file's +z (active k 5..28, 24 voxels; 20 across
    // in i and j): in the scene its long side is y.
    let (lo, hi) = built.shape.bounds();
    let e = hi - lo;
    assert!(e.y > e.x && e.y > e.z, "the volume's extent {e}");
    let emission = scene.medium.emission.as_ref().and_then(|e| e.grid()).map(|(g, _)| g.to_owned());
    assert_eq!(emission.as_deref(), Some("flame"), "Blender's glow comes from its flame");
    let report = built.density_report.as_deref().unwrap_or_default();
    assert!(report.contains("auto bake: density dense") && report.contains("light depth at"), "{report}");
}

#[test]
fn a_vector_grid_named_as_the_density_is_refused_with_the_scalar_grids() {
    let (mut scene, _) = opened_scene();
    let DensityDesc::Vdb(desc) = &mut scene.medium.density else { panic!() };
    desc.grid = Some("velocity".into());
    let e = RenderScene::build(&scene, &AssetSource::Dir(fixture_dir())).unwrap_err().to_string();
    assert!(e.contains("medium.density.grid") && e.contains("Tree_vec3s_5_4_3_HalfFloat"), "{e}");
    for grid in ["\"density\"", "\"shadow\"", "\"temperature\"", "\"flame\""] {
        assert!(e.contains(grid), "{grid} in {e}");
    }
}

#[test]
fn blenders_velocity_unit_is_guessed_and_moves_the_plume_as_fast_as_its_front_rises() {
    let (scene, built) = opened_scene();
    // Mantaflow's cells per time unit: 2.5 voxels (2 m / 48) per second.
    let voxel_m = 2.0 / 48.0;
    // (The file's map is f32: its voxel size is 2/48 to 1e-7 relative.)
    assert!((scene.render.velocity_scale / (2.5 * voxel_m) - 1.0).abs() < 1e-6, "{}", scene.render.velocity_scale);
    let velocity = built.velocity.as_ref().expect("a vdb density").get().expect("the file's velocity grid");
    // The density-weighted mean vertical speed (scene +y: Blender's +z) over a
    // lattice through the volume. The front rises 2 voxels (0.083 m) a frame,
    // 2.0 m/s at 24 fps (fixture README); the smoke behind it moves faster
    // (25 to 31 cells per time unit, 2.6 to 3.2 m/s). Read as world units per
    // second, the raw values would give about 27.
    let (lo, hi) = built.shape.bounds();
    let n = 32;
    let (mut weight, mut sum) = (0.0f64, 0.0f64);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let f = (glam::UVec3::new(i, j, k).as_vec3() + 0.5) / n as f32;
                let p = lo + (hi - lo) * f;
                let d = f64::from(volscope::density::DensityField::density(&built.medium.density, p));
                weight += d;
                sum += d * f64::from(velocity.at(p).y);
            }
        }
    }
    let mean_m_per_s = sum / weight;
    assert!((1.5..4.0).contains(&mean_m_per_s), "mean rise {mean_m_per_s} m/s");
}

#[test]
fn with_a_shutter_a_loaded_frame_brings_its_velocity_and_the_build_uses_it() {
    use volscope::render_scene::BakeCache;
    use volscope::render_scene::sequence::frame_source;
    let (mut scene, _) = opened_scene();
    let assets = AssetSource::Dir(fixture_dir());
    let mut cache = BakeCache::default();
    // Without a shutter the frame cache reads no velocity.
    let source = frame_source(&scene, &assets, &mut cache).unwrap().expect("a sequence");
    let (frame, _) = (source.loader)(11).unwrap();
    assert!(frame.velocity.is_none());
    scene.render.shutter = 0.5;
    let source = frame_source(&scene, &assets, &mut cache).unwrap().expect("a sequence");
    let (frame, bytes) = (source.loader)(12).unwrap();
    let (scale, lazy) = frame.velocity.clone().expect("the frame's velocity, read with it");
    assert_eq!(scale, scene.render.velocity_scale as f32);
    assert!(lazy.is_read());
    assert!(bytes > frame.density.grid.stats().bytes, "the velocity's bytes are counted: {bytes}");
    // Handed to the bake cache, the build moves the density by that very field.
    let emission = frame.emission.as_ref().map(|(d, e)| (d, e.clone()));
    cache.preload_vdb(&frame.desc, &assets, frame.density.clone(), emission, frame.velocity.clone());
    let built = RenderScene::build_cached(&scene, &assets, &mut cache).unwrap_or_else(|e| panic!("{e}"));
    let motion = built.medium.motion.as_ref().expect("motion blur");
    assert!(Arc::ptr_eq(&motion.velocity, lazy.get().unwrap()), "the build read the file again");
}
