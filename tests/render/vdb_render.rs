//! OpenVDB densities render like their `.vol` twins, on the CPU and the GPU, and
//! a file's transform places its grid (shifted origins, half floats,
//! non-uniform scale).
//!
//! The twin: `assets/vdb/blob_float.vdb` holds the 24^3 values of
//! `blob_twin.vol` at index (i, j, k), with a map that puts voxel (i, j, k) where
//! the `.vol` convention puts its cell centre. The two lookups differ only
//! outside the outermost voxel centres (the `.vol` clamps to the edge voxel, the
//! VDB blends toward its background), so the volume here is the box between
//! those centres: [-1 + h, 1 - h]^3 with h half a voxel.

use crate::common;
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::output::RgbImage;

const HALF_VOXEL: f64 = 1.0 / 24.0;

fn assets() -> String {
    format!("{}/assets/vdb", env!("CARGO_MANIFEST_DIR"))
}

fn twin_scene(density: &str, extra: &[&str]) -> volscope::RenderScene {
    let lo = -1.0 + HALF_VOXEL;
    let hi = 1.0 - HALF_VOXEL;
    let mut o = vec![
        "volume.shape=\"box\"".to_string(),
        format!("volume.min=[{lo}, {lo}, {lo}]"),
        format!("volume.max=[{hi}, {hi}, {hi}]"),
        format!("medium.density={density}"),
        "medium.sigma_a=1.0".into(),
        "medium.sigma_s=2.0".into(),
        "light.dir_to_light=[0.3, 1.0, 0.6]".into(),
        "light.irradiance=4.0".into(),
        "render.steps=48".into(),
        "render.light_steps=12".into(),
        "render.jitter=false".into(),
        "render.pixel_jitter=false".into(),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    let o: Vec<&str> = o.iter().map(String::as_str).collect();
    common::scene("", &o)
}

fn vdb(file: &str) -> String {
    format!("{{ kind = \"vdb\", path = \"{}/{file}\" }}", assets())
}

fn vol() -> String {
    format!("{{ kind = \"grid\", path = \"{}/blob_twin.vol\" }}", assets())
}

/// The `.vol` twin: its grid fills the scene's box, so it is built in
/// [-1, 1]^3 and then clipped to the same inner box as the VDB scenes.
fn vol_twin_scene(extra: &[&str]) -> volscope::RenderScene {
    let mut o = vec!["volume.min=[-1.0, -1.0, -1.0]", "volume.max=[1.0, 1.0, 1.0]"];
    o.extend_from_slice(extra);
    let mut s = twin_scene(&vol(), &o);
    s.shape = twin_scene(&vdb("blob_float.vdb"), &[]).shape;
    s
}

/// Largest |a - b| / max(|b|, floor) over pixels and channels.
fn max_rel(a: &RgbImage, b: &RgbImage, floor: f32) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| ((*x - *y).abs() / y.abs().max(glam::Vec3::splat(floor))).max_element())
        .fold(0.0, f32::max)
}

fn check(name: &str, actual: &RgbImage, expected: &RgbImage, tol: f32) {
    let e = max_rel(actual, expected, 1e-3);
    if e > tol {
        let dir = common::write_failure_images(name, actual, expected);
        panic!("{name}: max relative difference {e} > {tol}; images in {}", dir.display());
    }
}

fn render(backend: Backend, s: volscope::RenderScene) -> RgbImage {
    common::render_on(backend, Arc::new(s), 48, 48, 1)
}

/// f32 rounding of the two index maps differs (the .vol divides by its cell,
/// the VDB multiplies by 1/scale and adds an offset): a relative 1e-5 of the
/// radiance, as the issue asks, over a 48-step march of smooth values.
const TWIN_TOL: f32 = 1e-5;
/// Half floats keep 11 bits: values within 2^-11 relative, images within 1e-3.
const HALF_TOL: f32 = 1e-3;

/// The sparse grid itself, as the reader made it, light marched: no bake.
const SPARSE: &str = "render.auto_bake=false";

#[test]
fn vdb_twin_matches_vol_on_the_cpu() {
    let reference = render(Backend::Cpu, vol_twin_scene(&[]));
    assert!(reference.pixels.iter().any(|p| p.max_element() > 0.05), "the twin renders something");
    let sparse = |file: &str| render(Backend::Cpu, twin_scene(&vdb(file), &[SPARSE]));
    check("vdb-twin-cpu", &sparse("blob_float.vdb"), &reference, TWIN_TOL);
    check("vdb-twin-half-cpu", &sparse("blob_half.vdb"), &reference, HALF_TOL);
    for codec in ["blob_zip.vdb", "blob_raw.vdb", "blob_mask.vdb"] {
        check(codec, &sparse(codec), &reference, TWIN_TOL);
    }
}

#[test]
fn the_auto_bakes_dense_copy_renders_as_the_sparse_grid() {
    // The same light bake by hand on both sides: what differs is the dense copy
    // of the voxels, which blends the same values with weights equal to float
    // rounding (the twin's tolerance).
    let light = "render.bake_light=64";
    let sparse = render(Backend::Cpu, twin_scene(&vdb("blob_float.vdb"), &[SPARSE, light]));
    let auto = twin_scene(&vdb("blob_float.vdb"), &[light]);
    assert!(matches!(auto.medium.density, volscope::density::Density::Grid(_)), "the auto bake made a dense copy");
    assert!(auto.density_report.as_deref().is_some_and(|r| r.contains("auto bake: density dense")));
    check("vdb-auto-dense-cpu", &render(Backend::Cpu, auto), &sparse, TWIN_TOL);
}

#[test]
fn volpath_on_a_vdb_matches_its_twin_in_the_mean() {
    let o = ["render.integrator=\"volpath\"", "render.max_bounces=4"];
    let a = common::render_on(Backend::Cpu, Arc::new(twin_scene(&vdb("blob_float.vdb"), &o)), 16, 16, 256);
    let b = common::render_on(Backend::Cpu, Arc::new(vol_twin_scene(&o)), 16, 16, 256);
    let mean = |i: &RgbImage| i.pixels.iter().map(|p| p.x as f64).sum::<f64>() / i.pixels.len() as f64;
    // Both estimate the same image; same seed, and the densities agree to f32
    // rounding, so the paths are nearly the same: 1% on the mean is generous.
    let (ma, mb) = (mean(&a), mean(&b));
    assert!((ma - mb).abs() <= 0.01 * mb, "{ma} vs {mb}");
}

#[test]
fn transforms_place_the_grid() {
    // A vdb density without volume keys gets the grid's world box: the
    // active voxels (0..23) widened by one voxel, mapped by the file's map.
    let s = common::scene("", &[&format!("medium.density={}", vdb("blob_float.vdb"))]);
    let volscope::shape::Shape::Box { min, max } = s.shape else { panic!("{:?}", s.shape) };
    let s_voxel = 2.0f32 / 24.0;
    let lo = -1.0 + s_voxel / 2.0 - s_voxel;
    assert!((min - glam::Vec3::splat(lo)).abs().max_element() < 1e-6, "{min}");
    assert!((max - glam::Vec3::splat(-lo)).abs().max_element() < 1e-6, "{max}");
    // The half file sits at a shifted, negative index origin with the same
    // world positions: the same box.
    let h = common::scene("", &[&format!("medium.density={}", vdb("blob_half.vdb"))]);
    let volscope::shape::Shape::Box { min: hmin, max: hmax } = h.shape else { panic!() };
    assert!((hmin - min).abs().max_element() < 1e-5 && (hmax - max).abs().max_element() < 1e-5, "{hmin} {hmax}");
    // Non-uniform scale (2/24, 1/24, 3/24) and translation (0.25, -0.5, 0.1).
    let n = common::scene("", &[&format!("medium.density={}", vdb("nonuniform_scale.vdb"))]);
    let volscope::shape::Shape::Box { min: nmin, max: nmax } = n.shape else { panic!() };
    let sc = glam::Vec3::new(2.0, 1.0, 3.0) / 24.0;
    let t = glam::Vec3::new(0.25, -0.5, 0.1);
    assert!((nmin - (t - sc)).abs().max_element() < 1e-6, "{nmin}");
    assert!((nmax - (t + 24.0 * sc)).abs().max_element() < 1e-6, "{nmax}");
    // The scene's own transform, then fit.
    let f = common::scene(
        "",
        &[&format!("medium.density={{ kind = \"vdb\", path = \"{}/nonuniform_scale.vdb\", fit = true }}", assets())],
    );
    let volscope::shape::Shape::Box { min: fmin, max: fmax } = f.shape else { panic!() };
    assert!(((fmax - fmin).max_element() - 2.0).abs() < 1e-5, "{fmin} {fmax}");
    assert!(((fmin + fmax) * 0.5).abs().max_element() < 1e-5, "{fmin} {fmax}");
}

#[test]
fn the_non_uniform_scale_renders_the_reference_placement() {
    // The same blob stretched by the file's map and by an explicit .vol box
    // placed at the same cell centres: the same image inside the centres.
    let sc = [2.0 / 24.0, 1.0 / 24.0, 3.0 / 24.0];
    let t = [0.25, -0.5, 0.1];
    let lo: Vec<f64> = (0..3).map(|a| t[a]).collect();
    let hi: Vec<f64> = (0..3).map(|a| t[a] + 23.0 * sc[a]).collect();
    let vol_lo: Vec<f64> = (0..3).map(|a| t[a] - 0.5 * sc[a]).collect();
    let vol_hi: Vec<f64> = (0..3).map(|a| t[a] + 23.5 * sc[a]).collect();
    let base = [
        "volume.shape=\"box\"".to_string(),
        format!("volume.min=[{}, {}, {}]", lo[0], lo[1], lo[2]),
        format!("volume.max=[{}, {}, {}]", hi[0], hi[1], hi[2]),
        "camera.target=[0.25, 0.0, 1.5]".into(),
        "render.jitter=false".into(),
        "render.pixel_jitter=false".into(),
    ];
    let with = |d: String| {
        let mut o = base.to_vec();
        o.push(format!("medium.density={d}"));
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        common::scene("", &o)
    };
    let a = render(Backend::Cpu, with(vdb("nonuniform_scale.vdb")));
    // The .vol's box is given by its cell corners; the scene's volume clips
    // both to the centres. Build it through a placed grid.
    let grid =
        volscope::density::vol_file::read_vol(std::path::Path::new(&format!("{}/blob_twin.vol", assets()))).unwrap();
    let grid = grid
        .placed_in(
            glam::Vec3::new(vol_lo[0] as f32, vol_lo[1] as f32, vol_lo[2] as f32),
            glam::Vec3::new(vol_hi[0] as f32, vol_hi[1] as f32, vol_hi[2] as f32),
        )
        .unwrap();
    let mut b_scene = with(vdb("nonuniform_scale.vdb"));
    b_scene.medium.density = volscope::density::Density::Grid(Arc::new(grid));
    b_scene.medium.majorant = with(vol()).medium.majorant;
    let b = render(Backend::Cpu, b_scene);
    assert!(b.pixels.iter().any(|p| p.max_element() > 0.01));
    check("vdb-nonuniform", &a, &b, TWIN_TOL);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers); CI runs it with --include-ignored"]
fn vdb_twin_matches_vol_on_the_gpu() {
    let reference = render(Backend::Cpu, vol_twin_scene(&[]));
    let sparse = |file: &str| render(Backend::Gpu, twin_scene(&vdb(file), &[SPARSE]));
    check("vdb-twin-gpu", &sparse("blob_float.vdb"), &reference, TWIN_TOL);
    check("vdb-twin-half-gpu", &sparse("blob_half.vdb"), &reference, HALF_TOL);
    // The auto bake's dense copy on the GPU against the sparse grid on the CPU,
    // the light baked by hand alike on both.
    let light = "render.bake_light=64";
    let cpu = render(Backend::Cpu, twin_scene(&vdb("blob_float.vdb"), &[SPARSE, light]));
    check("vdb-auto-dense-gpu", &render(Backend::Gpu, twin_scene(&vdb("blob_float.vdb"), &[light])), &cpu, TWIN_TOL);
}

/// Two leaves 20000 voxels apart on every axis: a dense box of 20008^3 floats
/// (32 TB), far beyond any GPU buffer; the bricks are 3 and the page table 15 MB.
fn far_apart_scene() -> volscope::RenderScene {
    use volscope::vdb::{Leaf, Tree};
    let leaf = |origin: glam::IVec3, f: &dyn Fn(i32, i32, i32) -> f32| {
        let values = (0..512).map(|n| f(n >> 6, (n >> 3) & 7, n & 7)).collect();
        Leaf { origin, values, active: 512, mask: vec![u64::MAX; 8] }
    };
    let tree = Tree {
        background: 0.0,
        leaves: vec![
            leaf(glam::IVec3::ZERO, &|x, y, z| 1.0 + 0.2 * x as f32 - 0.1 * y as f32 + 0.05 * (z * z) as f32),
            leaf(glam::IVec3::splat(20000), &|_, _, _| 3.0),
        ],
        tiles: vec![],
    };
    let transform = volscope::vdb::IndexToWorld {
        scale: glam::DVec3::splat(0.25),
        translation: glam::DVec3::splat(-0.875),
        map_type: "UniformScaleTranslateMap",
    };
    let grid = volscope::density::SparseGrid::from_tree(&tree, transform).unwrap();
    let mut s = twin_scene(
        &vdb("blob_float.vdb"),
        &["volume.min=[-0.875, -0.875, -0.875]", "volume.max=[0.875, 0.875, 0.875]"],
    );
    s.medium.density = volscope::density::Density::Sparse(Arc::new(grid));
    let shape = s.shape;
    s.medium.majorant = volscope::medium::Majorant::Grid(Arc::new(
        volscope::medium::majorant::MajorantGrid::build(&s.medium.density, shape, 16).unwrap(),
    ));
    s
}

#[test]
fn a_sparse_grid_with_a_huge_dense_box_renders_on_the_cpu() {
    let s = far_apart_scene();
    let volscope::density::Density::Sparse(g) = &s.medium.density else { panic!() };
    let st = g.stats();
    assert!(st.bytes < 32 << 20, "{st:?}");
    let img = render(Backend::Cpu, s);
    assert!(img.pixels.iter().any(|p| p.max_element() > 0.05));
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers); CI runs it with --include-ignored"]
fn a_sparse_grid_with_a_huge_dense_box_renders_on_the_gpu() {
    let cpu = render(Backend::Cpu, far_apart_scene());
    check("vdb-far-apart-gpu", &render(Backend::Gpu, far_apart_scene()), &cpu, TWIN_TOL);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers); CI runs it with --include-ignored"]
fn the_blackbody_plume_renders_the_same_on_the_gpu() {
    // Deterministic march (no jitter): the two backends differ by float
    // rounding only; 1e-4 relative allows for the GPU's fused multiply-adds
    // over 96 steps with 24 light steps each and the table's interpolation.
    let s = || {
        let mut o: Vec<String> = ["render.jitter=false", "render.pixel_jitter=false"].map(String::from).to_vec();
        o.push("render.sampler=\"independent\"".into());
        common::preset("vdb_plume", &o.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let cpu = common::render_on(Backend::Cpu, Arc::new(s()), 40, 40, 1);
    assert!(cpu.pixels.iter().any(|p| p.x > p.z * 1.5 && p.x > 0.02), "the plume glows orange somewhere");
    let gpu = common::render_on(Backend::Gpu, Arc::new(s()), 40, 40, 1);
    let e = max_rel(&gpu, &cpu, 1e-2);
    if e > 1e-4 {
        let dir = common::write_failure_images("vdb-plume-gpu", &gpu, &cpu);
        panic!("vdb_plume: GPU vs CPU {e}; images in {}", dir.display());
    }
}

/// The 128^3 tile of tiles.vdb holds 0.25 over world [0, 2)^3 (voxel 1/64):
/// inside it, a blackbody of that grid at `scale` kelvin per unit is the
/// constant Le of one temperature, and a grid scale the constant colour / 4.
fn tile_scene(emission: &str) -> volscope::RenderScene {
    let f = format!("{}/tiles.vdb", assets());
    common::scene(
        "",
        &[
            "volume.shape=\"box\"",
            "volume.min=[0.2, 0.2, 0.2]",
            "volume.max=[1.8, 1.8, 1.8]",
            "camera.eye=[1.0, 1.0, 5.0]",
            "camera.target=[1.0, 1.0, 1.0]",
            "medium.sigma_a=0.8",
            "medium.sigma_s=0.0",
            &format!("medium.density={{ kind = \"vdb\", path = \"{f}\" }}"),
            &format!("medium.emission={emission}"),
            "render.jitter=false",
            "render.pixel_jitter=false",
        ],
    )
}

#[test]
fn grid_driven_emission_of_a_constant_grid_is_the_constant_emission() {
    let f = format!("{}/tiles.vdb", assets());
    let bb = render(
        Backend::Cpu,
        tile_scene(&format!(
            "{{ kind = \"blackbody\", grid = \"density\", path = \"{f}\", scale = 8000, intensity = 2.0 }}"
        )),
    );
    let le = volscope::blackbody::emitted_radiance(2000.0, 2.0);
    let constant = render(Backend::Cpu, tile_scene(&format!("[{}, {}, {}]", le.x, le.y, le.z)));
    assert!(constant.pixels.iter().any(|p| p.x > 0.01), "{le}");
    // The grid is the constant 0.25 (exact); the table is linear in T with 1024
    // entries up to the grid's hottest value, 1.5 * 8000 = 12000 K (11.7 K
    // apart). Blue is clipped out of the gamut below 1900 K: that kink, 100 K
    // away, bends blue's curve enough for the linear table to be 1e-3 off in
    // blue (measured 8.8e-4 relative); red and green are far closer.
    check("vdb-blackbody-constant", &bb, &constant, 1.5e-3);
    let gs = render(Backend::Cpu, tile_scene("{ kind = \"grid_scale\", grid = \"density\", color = [4.0, 2.0, 0.0] }"));
    let c = render(Backend::Cpu, tile_scene("[1.0, 0.5, 0.0]"));
    check("vdb-grid-scale-constant", &gs, &c, 1e-5);
    assert!(gs.pixels.iter().all(|p| p.z == 0.0));
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers); CI runs it with --include-ignored"]
fn grid_scale_emission_renders_the_same_on_the_gpu() {
    let s = || tile_scene("{ kind = \"grid_scale\", grid = \"density\", color = [4.0, 2.0, 0.5] }");
    let cpu = render(Backend::Cpu, s());
    check("vdb-grid-scale-gpu", &render(Backend::Gpu, s()), &cpu, 1e-4);
}
