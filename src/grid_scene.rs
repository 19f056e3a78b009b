//! A scene of its own for a grid file opened alone (`volscope view
//! smoke.vdb`, `volscope view cloud.vol`, or the viewer's Open button): the
//! grid is the density, the volume is the grid's box, and the camera, light
//! and coefficients are chosen to show it.
//!
//! How it works: the density points at the file by its absolute path. An
//! OpenVDB grid places itself by the file's transform and, with no volume key,
//! the volume is the box around its active voxels; a `.vol` grid fills the
//! volume, which is set to the box the file's header records. What places
//! the grid and chooses its mapping is read here (the `.vdb`'s density grid,
//! as the build reads it, and its emission grid for its hottest value; the
//! `.vol`'s header alone); the build reads them again (it keeps no scene
//! opened elsewhere). The camera looks at the box's
//! centre from the front and a little above, at the distance where the box's
//! bounding sphere fits the field of view. The coefficients give an optical
//! depth of [`OPTICAL_DEPTH`] across the longest side at density 1 (files from
//! other tools keep densities near [0, 1] but boxes of any size), with albedo
//! [`ALBEDO`]. The light comes from above, in front and to the left, with
//! irradiance [`IRRADIANCE`].
//!
//! An OpenVDB file's grids get the roles [`crate::vdb::roles`] guesses from
//! their names: the density grid, and blackbody emission from the emission
//! grid, mapped to kelvin by [`guessed_blackbody`]: a flame mask as Blender
//! shows its flame (3000 K at 1), a temperature whose hottest value is above
//! [`KELVIN_ABOVE`] as kelvin, any other temperature as Blender's Principled
//! Volume reads a temperature attribute (1000 K per unit); the intensity is
//! the one Blender's Quick Smoke sets (1). A Blender file is also turned
//! upright (`up = "z"`) and given Blender's velocity unit
//! (`render.velocity_scale`, [`BLENDER_VOXELS_PER_SECOND`] voxels a second).

use crate::assets::AssetSource;
use crate::density::vol_file::{HEADER_BYTES, VolHeader, parse_header};
use crate::scene::{BlackbodyDesc, DensityDesc, EmissionDesc, GridDesc, Rgb, Scene, ShapeKind, VdbDesc, VolumeDesc};
use crate::vdb::roles::{EmissionGuess, RoleGuess, guess_roles};
use glam::DVec3;
use std::path::Path;

/// Optical depth across the box's longest side at density 1: thick enough to
/// show the grid's shape and self-shadowing, thin enough to see into it.
pub const OPTICAL_DEPTH: f64 = 4.0;
/// sigma_s / sigma_t: a bright smoke.
pub const ALBEDO: f64 = 0.8;
/// The light's irradiance (see [`grid_file_scene`]).
pub const IRRADIANCE: f64 = 8.0;
/// The camera's direction from the box centre (normalised when used).
const VIEW_DIR: [f64; 3] = [0.0, 0.35, 1.0];
/// The bounding sphere fills this fraction of the field of view's height.
const FILL: f64 = 0.85;
/// A temperature grid whose hottest value is above this is in kelvin: a fire
/// in kelvin is far hotter (and below 100 K nothing glows anyway), and the
/// normalised temperatures Blender and Houdini write stay below about 10.
pub const KELVIN_ABOVE: f32 = 100.0;

/// The blackbody a guessed emission grid gets, from whether it is a flame
/// mask and from its hottest value (see the module doc).
pub fn guessed_blackbody(guess: &EmissionGuess, hottest: f32) -> BlackbodyDesc {
    if guess.flame {
        BlackbodyDesc::blender_flame(&guess.grid)
    } else if hottest > KELVIN_ABOVE {
        BlackbodyDesc::kelvin(&guess.grid)
    } else {
        BlackbodyDesc::blender_attribute(&guess.grid)
    }
}

/// The roles guessed for the OpenVDB file at `path` (resolved in `dir`), and
/// the emission they give: the guess's grid read for its hottest value.
pub fn guessed_roles(
    path: &str,
    dir: &AssetSource,
) -> Result<(RoleGuess, Option<BlackbodyDesc>), crate::error::SceneError> {
    let (resolved, file) = crate::assets::load_vdb(dir, path, "medium.density.path")?;
    let guess = guess_roles(file.grids());
    let emission = match &guess.emission {
        Some(e) => {
            let grid = file.read_grid(&e.grid).map_err(|source| crate::error::SceneError::Vdb {
                key: "medium.emission.grid",
                path: resolved.clone(),
                source,
            })?;
            Some(guessed_blackbody(e, grid.tree.value_range().1))
        }
        None => None,
    };
    Ok((guess, emission))
}

/// Which grid file format `path` names by its extension, if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridFormat {
    /// OpenVDB (`.vdb`).
    Vdb,
    /// Mitsuba's dense grid (`.vol`).
    Vol,
}

impl GridFormat {
    /// The format of `path`, from its extension (any case).
    pub fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "vdb" => Some(Self::Vdb),
            "vol" => Some(Self::Vol),
            _ => None,
        }
    }
}

/// The scene that shows the grid file at `path` (see the module doc).
pub fn grid_file_scene(path: &Path, format: GridFormat) -> Result<Scene, crate::LoadError> {
    let path = std::path::absolute(path).map_err(|source| crate::LoadError::Read { path: path.to_owned(), source })?;
    let mut scene = Scene { background: Rgb([0.03, 0.035, 0.045]), ..Scene::default() };
    let file = path.display().to_string();
    let grid_error = |message: String| crate::LoadError::GridFile { path: path.clone(), message };
    let (lo, hi) = match format {
        GridFormat::Vdb => {
            // The roles from the names, then the density read as the build
            // reads it, for its world box.
            let dir = AssetSource::Dir(path.parent().map(Path::to_path_buf).unwrap_or_default());
            let (guess, emission) = guessed_roles(&file, &dir)?;
            let density = guess.density().map(str::to_owned);
            // Blender's caches are Z-up (docs/vdb.md): stood upright in volscope's Y-up world.
            let up = match guess.writer {
                crate::vdb::roles::Writer::Blender => crate::scene::UpAxis::Z,
                crate::vdb::roles::Writer::Other => crate::scene::UpAxis::Y,
            };
            let desc = VdbDesc { path: file, grid: density, scale: 1.0, up, transform: None, fit: false };
            let vdb = crate::render_scene::vdb::load(&desc, &dir)?;
            if guess.writer == crate::vdb::roles::Writer::Blender {
                scene.render.velocity_scale = blender_velocity_scale(&vdb);
            }
            scene.medium.emission = emission.map(EmissionDesc::Blackbody);
            let grid = Some(vdb.name.clone());
            // A grid without active voxels has no box: the default volume's, as built.
            let own_box =
                vdb.grid.world_bounds().map_or((DVec3::NEG_ONE, DVec3::ONE), |(lo, hi)| (lo.as_dvec3(), hi.as_dvec3()));
            match sequence_of(&path, &dir) {
                Some((pattern, frame, timeline)) => {
                    // One frame of a sequence: the scene plays the sequence from it,
                    // in a volume that holds the first, this and the last frame.
                    let desc = VdbDesc { path: pattern, grid, ..desc };
                    let lo_hi = sequence_box(&desc, &timeline, frame, &dir, own_box);
                    scene.medium.density = DensityDesc::Vdb(desc);
                    scene.animation.frame = Some(frame);
                    scene.volume = VolumeDesc {
                        shape: Some(ShapeKind::Box),
                        min: Some(lo_hi.0.to_array()),
                        max: Some(lo_hi.1.to_array()),
                        ..VolumeDesc::default()
                    };
                    lo_hi
                }
                None => {
                    scene.medium.density = DensityDesc::Vdb(VdbDesc { grid, ..desc });
                    own_box
                }
            }
        }
        GridFormat::Vol => {
            // The header alone: the voxels are read when the scene is built.
            let header = read_vol_header(&path).map_err(grid_error)?;
            let (lo, hi) = (header.min.as_dvec3(), header.max.as_dvec3());
            scene.volume = VolumeDesc {
                shape: Some(ShapeKind::Box),
                min: Some(lo.to_array()),
                max: Some(hi.to_array()),
                ..VolumeDesc::default()
            };
            scene.medium.density = DensityDesc::Grid(GridDesc { path: file, scale: 1.0 });
            (lo, hi)
        }
    };
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(f64::MIN_POSITIVE);
    let longest = (hi - lo).max_element().max(f64::MIN_POSITIVE);
    let half_fov = (scene.camera.fov_y_deg * 0.5).to_radians();
    let distance = radius / (half_fov.tan() * FILL);
    scene.camera.eye = (centre + DVec3::from(VIEW_DIR).normalize() * distance).to_array();
    scene.camera.target = centre.to_array();
    let sigma_t = OPTICAL_DEPTH / longest;
    scene.medium.sigma_s = Rgb::grey(sigma_t * ALBEDO);
    scene.medium.sigma_a = Rgb::grey(sigma_t * (1.0 - ALBEDO));
    scene.light.dir_to_light = [-0.4, 1.0, 0.5];
    // An optically thick isotropic medium sends back about albedo E / (4 pi) by
    // single scattering: 0.5 at E = 8, a bright cloud rather than a grey one.
    scene.light.irradiance = Rgb::grey(IRRADIANCE);
    // Steps scale with the box: the default count spans it whatever its size.
    // The bakes are the auto bake's (render_scene::auto_bake): a dense copy of
    // the voxels and the light depth at 4 cells a voxel.
    Ok(scene)
}

/// `render.velocity_scale` for a Blender (Mantaflow) cache: its velocity is
/// in cells per Mantaflow time unit, and a frame lasts 0.1 * 25 / fps *
/// time_scale of those (Blender's `DT_DEFAULT`), so one unit is 2.5 voxels
/// per second whatever the fps, at the domain's default time scale of 1
/// (measured in Blender 3.4: docs/vdb.md). The voxel size is the density's,
/// in the file's world units (Mantaflow's cells are cubes); `up` turns it
/// without changing its length.
fn blender_velocity_scale(vdb: &crate::render_scene::vdb::VdbDensity) -> f64 {
    let linear = vdb.grid.placement().linear;
    let voxel = (linear.x_axis.length() + linear.y_axis.length() + linear.z_axis.length()) / 3.0;
    BLENDER_VOXELS_PER_SECOND * voxel
}

/// Voxels per second of one unit of a Blender (Mantaflow) velocity at time
/// scale 1: 1 / (0.1 * 25) time units a second.
pub const BLENDER_VOXELS_PER_SECOND: f64 = 2.5;

/// The sequence `path` is a frame of, if its name ends in a frame number
/// (`fluid_data_0012.vdb`) and another frame of the same pattern lies beside it:
/// the pattern (absolute, `####` as wide as the number), the frame, the timeline.
fn sequence_of(path: &Path, dir: &AssetSource) -> Option<(String, i64, crate::sequence::Timeline)> {
    let stem = path.file_stem()?.to_str()?;
    let ext = path.extension()?.to_str()?;
    let digits = stem.bytes().rev().take_while(u8::is_ascii_digit).count();
    if digits == 0 {
        return None;
    }
    let (base, number) = stem.split_at(stem.len() - digits);
    let frame: i64 = number.parse().ok()?;
    let pattern = path.with_file_name(format!("{base}{}.{ext}", "#".repeat(digits)));
    let pattern = pattern.to_str()?.to_owned();
    let parsed = crate::sequence::pattern::FramePattern::parse(&pattern).ok()??;
    let timeline = crate::sequence::Timeline::from_pattern(parsed, &Default::default(), dir).ok()?;
    (timeline.on_disk.len() >= 2 && timeline.on_disk.contains(&frame)).then_some((pattern, frame, timeline))
}

/// The box around the active voxels of the first, the opened and the last frame
/// of a sequence (a plume usually grows, so its ends bound it; reading every
/// frame to open one would take long for a long cache). Frames that cannot be
/// read add nothing: the build names them when they are shown.
fn sequence_box(
    desc: &VdbDesc,
    timeline: &crate::sequence::Timeline,
    frame: i64,
    dir: &AssetSource,
    own: (DVec3, DVec3),
) -> (DVec3, DVec3) {
    let mut b = own;
    for f in [timeline.first, timeline.last] {
        if f == frame || timeline.missing.contains(&f) {
            continue;
        }
        let Ok(path) = timeline.frame_path(f) else { continue };
        let one = VdbDesc { path, ..desc.clone() };
        if let Some((lo, hi)) = crate::render_scene::vdb::load(&one, dir).ok().and_then(|v| v.grid.world_bounds()) {
            b = (b.0.min(lo.as_dvec3()), b.1.max(hi.as_dvec3()));
        }
    }
    b
}

/// The header of the `.vol` file at `path` (its first 48 bytes), checked
/// against the file's length.
fn read_vol_header(path: &Path) -> Result<VolHeader, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let len = file.metadata().map_err(|e| e.to_string())?.len();
    let mut head = Vec::with_capacity(HEADER_BYTES as usize);
    file.take(HEADER_BYTES).read_to_end(&mut head).map_err(|e| e.to_string())?;
    parse_header(&head, len).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render_scene::RenderScene;
    use std::path::PathBuf;

    fn asset(name: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(name)
    }

    #[test]
    fn a_vdb_scene_frames_the_grid_box_and_scales_its_coefficients() {
        let scene = grid_file_scene(&asset("assets/vdb/two_grids.vdb"), GridFormat::Vdb).unwrap();
        let built = RenderScene::build(&scene, &AssetSource::Embedded).unwrap();
        let (lo, hi) = built.shape.bounds();
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
        let centre = (lo + hi) * 0.5;
        assert!((DVec3::from(scene.camera.target) - centre).length() < 1e-9);
        // The box's bounding sphere is inside the field of view, and fills most of it.
        let eye = DVec3::from(scene.camera.eye);
        let angle = ((hi - lo).length() * 0.5 / (eye - centre).length()).asin().to_degrees();
        let half = scene.camera.fov_y_deg * 0.5;
        assert!(angle < half && angle > 0.6 * half, "the sphere spans {angle} of {half} degrees");
        let sigma_t = scene.medium.sigma_a.0[0] + scene.medium.sigma_s.0[0];
        assert!((sigma_t * (hi - lo).max_element() - OPTICAL_DEPTH).abs() < 1e-9);
        assert!(matches!(scene.medium.density, DensityDesc::Vdb(_)));
    }

    #[test]
    fn a_frame_of_a_sequence_opens_the_sequence_at_that_frame() {
        let file = asset("tests/fixtures/sequence/blob_0002.vdb");
        let scene = grid_file_scene(&file, GridFormat::Vdb).unwrap();
        let DensityDesc::Vdb(v) = &scene.medium.density else { panic!("not a vdb") };
        assert!(v.path.ends_with("blob_####.vdb"), "{}", v.path);
        assert_eq!(scene.animation.frame, Some(2));
        let built = RenderScene::build(&scene, &AssetSource::Embedded).unwrap();
        assert_eq!(built.shown_frame.as_ref().map(|f| (f.frame, f.timeline.last)), Some((2, 4)));
        // The volume holds the first and the last frame's blobs (0.75 apart in y).
        let (lo, hi) = built.shape.bounds();
        assert!(hi.y - lo.y > 0.75 + 0.3, "{lo} {hi}");
        // A file whose number has no sibling stays a single file.
        let single = grid_file_scene(&asset("assets/vdb/blob_float.vdb"), GridFormat::Vdb).unwrap();
        assert_eq!(single.animation.frame, None);
    }

    #[test]
    fn a_vol_scene_is_the_file_box_and_a_bad_file_names_itself() {
        let scene = grid_file_scene(&asset("assets/grids/cloud64.vol"), GridFormat::Vol).unwrap();
        assert_eq!(scene.volume.shape, Some(ShapeKind::Box));
        assert_eq!((scene.volume.min, scene.volume.max), (Some([-1.0; 3]), Some([1.0; 3])));
        let e = grid_file_scene(&asset("assets/vdb/README.md"), GridFormat::Vol).unwrap_err().to_string();
        assert!(e.contains("README.md"), "{e}");
        // A header promising more voxels than the file holds is refused from the header alone.
        let mut bytes = std::fs::read(asset("assets/grids/cloud64.vol")).unwrap();
        bytes.truncate(1000);
        let cut = std::env::temp_dir().join(format!("volscope-grid-scene-cut-{}.vol", std::process::id()));
        std::fs::write(&cut, &bytes).unwrap();
        let e = grid_file_scene(&cut, GridFormat::Vol).unwrap_err().to_string();
        let _ = std::fs::remove_file(&cut);
        assert!(e.contains("volscope-grid-scene-cut") && e.contains("1000"), "{e}");
        assert_eq!(GridFormat::of(Path::new("a/B.VDB")), Some(GridFormat::Vdb));
        assert_eq!(GridFormat::of(Path::new("a.vol")), Some(GridFormat::Vol));
        assert_eq!(GridFormat::of(Path::new("a.toml")), None);
    }
}
