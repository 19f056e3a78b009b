//! Grid roles guessed from names (`volscope::vdb::roles`) for the grid name sets
//! Blender's Mantaflow, Houdini and EmberGen write, what a `.vdb` opened alone
//! takes from them (`grid_file_scene`: density, blackbody emission and its
//! mapping to kelvin), what `volscope info` prints of them, and the refusals of
//! an emission naming a missing or a vector grid.
//!
//! The files are written here with volscope's writer: every scalar grid the
//! same 8^3 blob (values up to `peak`), vector grids a constant velocity, in a
//! unit box.

use glam::{DVec3, IVec3, UVec3};
use std::path::{Path, PathBuf};
use volscope::grid_scene::{GridFormat, grid_file_scene};
use volscope::scene::{BlackbodyDesc, DensityDesc, EmissionDesc, Scene, VdbDesc};
use volscope::vdb::roles::{GridRole, RoleReason, Writer, guess_roles};
use volscope::vdb::write::{DenseVoxels, GridToWrite, cell_centred_transform, encode_vdb, sparse_from_dense};
use volscope::vdb::{VdbFile, write::WriteCompression};
use volscope::{AssetSource, RenderScene};

const N: u32 = 8;

/// A grid to write: a scalar blob peaking at the value given, or a vector grid.
enum G {
    Scalar(&'static str, f32),
    Vec3(&'static str),
}

/// The bytes of a file holding `grids`, in that order.
fn file_bytes(grids: &[G]) -> Vec<u8> {
    let dims = UVec3::splat(N);
    let xf = cell_centred_transform(DVec3::ZERO, DVec3::ONE, dims);
    let blob: Vec<f32> = (0..N * N * N)
        .map(|i| {
            let p = IVec3::new((i % N) as i32, ((i / N) % N) as i32, (i / (N * N)) as i32).as_vec3();
            (1.0 - ((p - glam::Vec3::splat(3.5)) / 3.5).length_squared()).max(0.0)
        })
        .collect();
    let out: Vec<GridToWrite> = grids
        .iter()
        .map(|g| match g {
            G::Scalar(name, peak) => {
                let values = blob.iter().map(|v| v * peak).collect();
                let dense = DenseVoxels { origin: IVec3::ZERO, dims, values };
                GridToWrite::fog_volume(name, xf, sparse_from_dense(&dense, 0.0, None).unwrap())
            }
            G::Vec3(name) => {
                let dense = DenseVoxels { origin: IVec3::ZERO, dims, values: vec![[0.0, 1.0, 0.0]; blob.len()] };
                GridToWrite::velocity(name, xf, sparse_from_dense(&dense, [0.0; 3], None).unwrap())
            }
        })
        .collect();
    encode_vdb(&out, WriteCompression::None).unwrap()
}

/// Writes `grids` as `name` in a fresh folder for `test`; the file's path.
fn write_file(test: &str, name: &str, grids: &[G]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("volscope-vdb-roles-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, file_bytes(grids)).unwrap();
    path
}

/// Blender 3.4's Mantaflow with fire, in its file order (a cache written by
/// Blender here): temperature and flame normalised.
fn blender() -> Vec<G> {
    vec![
        G::Vec3("velocity"),
        G::Scalar("density", 1.0),
        G::Scalar("shadow", 1.0),
        G::Scalar("temperature", 2.9),
        G::Scalar("flame", 0.96),
    ]
}

/// The roles, by grid, of a file holding `grids`.
fn roles(grids: &[G]) -> (Writer, Vec<(String, GridRole, RoleReason)>) {
    let f = VdbFile::from_bytes(file_bytes(grids)).unwrap();
    let g = guess_roles(f.grids());
    (g.writer, g.grids.into_iter().map(|x| (x.name, x.role, x.reason)).collect())
}

fn row(name: &str, role: GridRole, reason: RoleReason) -> (String, GridRole, RoleReason) {
    (name.to_owned(), role, reason)
}

#[test]
fn blender_houdini_and_embergen_grid_names_get_their_roles() {
    use GridRole::*;
    use RoleReason::*;
    let vec3 = || NotScalar("Tree_vec3s_5_4_3".into());
    // Blender: density, blackbody from the flame; its temperature (heat) and
    // light cache unused.
    let (writer, r) = roles(&blender());
    assert_eq!(writer, Writer::Blender);
    assert_eq!(
        r,
        [
            row("velocity", Unused, vec3()),
            row("density", Density, DensityName("density")),
            row("shadow", Unused, LightCache),
            row("temperature", Unused, BlenderHeat),
            row("flame", Blackbody, BlenderFlame("flame")),
        ]
    );
    // Houdini's pyro: the temperature wins over heat and flame; `vel` split
    // into scalar components is still a velocity.
    let houdini = [
        G::Scalar("density", 1.0),
        G::Scalar("heat", 1.0),
        G::Scalar("flame", 1.0),
        G::Scalar("temperature", 2.0),
        G::Vec3("vel"),
        G::Scalar("vel.x", 1.0),
    ];
    let (writer, r) = roles(&houdini);
    assert_eq!(writer, Writer::Other);
    assert_eq!(
        r,
        [
            row("density", Density, DensityName("density")),
            row("heat", Unused, Outranked("temperature".into())),
            row("flame", Unused, Outranked("temperature".into())),
            row("temperature", Blackbody, TemperatureName("temperature")),
            row("vel", Unused, vec3()),
            row("vel.x", Unused, Velocity),
        ]
    );
    // EmberGen-style names, capitalised: no temperature, so the fire.
    let embergen = [G::Scalar("Density", 1.0), G::Scalar("Fire", 1.0), G::Vec3("Velocity")];
    let (writer, r) = roles(&embergen);
    assert_eq!(writer, Writer::Other);
    assert_eq!(
        r,
        [
            row("Density", Density, DensityName("density")),
            row("Fire", Blackbody, FlameName("fire")),
            row("Velocity", Unused, vec3())
        ]
    );
    // Other density and temperature words, by priority: "smoke" over "dens", "heat" over "temp".
    let (_, r) =
        roles(&[G::Scalar("dens", 1.0), G::Scalar("temp", 1.0), G::Scalar("smoke", 1.0), G::Scalar("heat", 1.0)]);
    assert_eq!(
        r,
        [
            row("dens", Unused, Outranked("smoke".into())),
            row("temp", Unused, Outranked("heat".into())),
            row("smoke", Density, DensityName("smoke")),
            row("heat", Blackbody, TemperatureName("heat")),
        ]
    );
}

/// The emission `grid_file_scene` gives a file holding `grids`.
fn emission_of(test: &str, grids: &[G]) -> (Scene, Option<EmissionDesc>) {
    let path = write_file(test, "frame.vdb", grids);
    let scene = grid_file_scene(&path, GridFormat::Vdb).unwrap();
    let e = scene.medium.emission.clone();
    (scene, e)
}

#[test]
fn a_blender_file_opened_alone_glows_by_blackbody_from_its_flame() {
    let (scene, e) = emission_of("blender", &blender());
    let DensityDesc::Vdb(v) = &scene.medium.density else { panic!("not a vdb: {:?}", scene.medium.density) };
    assert_eq!(v.grid.as_deref(), Some("density"));
    let Some(EmissionDesc::Blackbody(b)) = &e else { panic!("no blackbody: {e:?}") };
    // Blender's flame: 3000 K at flame 1, Quick Smoke's intensity 1.
    assert_eq!((b.grid.as_str(), b.path.as_deref(), b.scale, b.offset, b.intensity), ("flame", None, 3000.0, 0.0, 1.0));
    assert_eq!(b, &BlackbodyDesc::blender_flame("flame"));
    // It builds: the renderer reads the flame as the temperature.
    let dir = AssetSource::Dir(PathBuf::new());
    let built = RenderScene::build(&scene, &dir).unwrap();
    assert!(
        matches!(built.medium.emission, Some(volscope::emission::Emission::Blackbody { scale, .. }) if scale == 3000.0)
    );
    // A Blender smoke without fire has no flame: no emission (its temperature is heat).
    let (_, e) = emission_of(
        "blender-smoke",
        &[G::Scalar("density", 1.0), G::Scalar("shadow", 1.0), G::Scalar("temperature", 2.0)],
    );
    assert_eq!(e, None);
}

#[test]
fn a_temperature_maps_as_kelvin_above_100_and_else_as_blender_reads_an_attribute() {
    let (_, e) = emission_of("kelvin", &[G::Scalar("density", 1.0), G::Scalar("temperature", 2000.0)]);
    assert_eq!(e, Some(EmissionDesc::Blackbody(BlackbodyDesc::kelvin("temperature"))));
    let (_, e) = emission_of("normalised", &[G::Scalar("density", 1.0), G::Scalar("temperature", 2.5)]);
    assert_eq!(e, Some(EmissionDesc::Blackbody(BlackbodyDesc::blender_attribute("temperature"))));
    let Some(EmissionDesc::Blackbody(b)) = e else { unreachable!() };
    assert_eq!((b.scale, b.intensity), (1000.0, 1.0), "Blender's default Temperature, Quick Smoke's intensity");
    let (_, e) = emission_of("none", &[G::Scalar("density", 1.0), G::Scalar("mask", 1.0)]);
    assert_eq!(e, None, "no grid named like an emission");
}

/// The build error of a scene with the density `density` of `path` and a
/// blackbody from `grid`.
fn emission_error(path: &Path, density: &str, grid: &str) -> String {
    let mut scene = Scene::default();
    scene.medium.density = DensityDesc::Vdb(VdbDesc {
        path: path.display().to_string(),
        grid: Some(density.into()),
        scale: 1.0,
        up: Default::default(),
        transform: None,
        fit: false,
    });
    scene.medium.emission = Some(EmissionDesc::Blackbody(BlackbodyDesc::kelvin(grid)));
    RenderScene::build(&scene, &AssetSource::Dir(PathBuf::new())).map(|_| ()).unwrap_err().to_string()
}

#[test]
fn an_emission_naming_a_missing_or_a_vector_grid_is_refused_naming_the_key_and_the_grids() {
    let path = write_file("refusals", "frame.vdb", &blender());
    let e = emission_error(&path, "density", "flam");
    for part in ["medium.emission.grid", "\"flam\"", "\"density\"", "\"flame\"", "\"velocity\"", "frame.vdb"] {
        assert!(e.contains(part), "{part} missing from: {e}");
    }
    let e = emission_error(&path, "density", "velocity");
    for part in [
        "medium.emission.grid",
        "\"velocity\"",
        "Tree_vec3s_5_4_3",
        "\"density\", \"shadow\", \"temperature\", \"flame\"",
    ] {
        assert!(e.contains(part), "{part} missing from: {e}");
    }
}

#[test]
fn info_prints_the_roles_and_the_emission_mapping() {
    let path = write_file("info", "frame.vdb", &blender());
    let o = crate::common::volscope(&["info".as_ref(), path.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "roles guessed from the names (Blender's Mantaflow: the file has a \"shadow\" grid):",
        "\"density\": density (named like a density (\"density\"))",
        "\"shadow\": unused (Blender's light cache, not a density)",
        "\"temperature\": unused (Blender's normalised heat",
        "\"flame\": emission by blackbody (Blender's flame",
        "emission: blackbody from \"flame\", T = (value - 0) * 3000 K, intensity 1",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
}
