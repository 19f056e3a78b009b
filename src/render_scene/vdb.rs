//! A vdb density: the OpenVDB file read, its grid chosen and placed, and turned
//! into a [`SparseGrid`], kept in the [`super::BakeCache`] so that a viewer edit
//! of anything else does not read the file again.
//!
//! How it works: the grid is placed by the file's own index-to-world map, then
//! by the scene's [`placement`]: `up` (a Z-up file turned by -90 degrees about
//! x), then `transform` (`world' = translate + scale * (R_rotate * world)`,
//! `R_rotate = Rz * Ry * Rx`, Blender's "XYZ Euler"), then, with `fit = true`,
//! scaled uniformly and centred so that the active voxels' box (as
//! [`SparseGrid::world_bounds`] gives it, the box around the turned box) fills
//! [-1, 1]^3 along its longest axis. `scale` multiplies the values last. The
//! steps compose as affine maps ([`Placement`]); without a turn they are the
//! per-axis products and sums they always were, bit for bit.

use crate::assets::AssetSource;
use crate::blackbody::BlackbodyTable;
use crate::density::{Placement, SparseGrid, rotation_xyz_deg};
use crate::emission::Emission;
use crate::error::SceneError;
use crate::limits::MAX_VALUE;
use crate::scene::{EmissionDesc, UpAxis, VdbDesc};
use crate::vdb::{GridChoice, ValueKind, VdbFile};
use glam::{DMat3, DVec3};
use std::path::PathBuf;
use std::sync::Arc;

/// A grid read from an OpenVDB file for a scene, with what to tell the user.
#[derive(Clone, Debug)]
pub struct VdbDensity {
    /// The grid, placed and scaled.
    pub grid: Arc<SparseGrid>,
    /// The file as resolved.
    pub path: PathBuf,
    /// The file as the scene names it.
    pub scene_path: String,
    /// The grid's name.
    pub name: String,
    /// One line: which grid was chosen and why, and what it holds.
    pub report: String,
    /// What the scene's `up`, `transform` and `fit` do after the file's map:
    /// applied to the emission's grid too, so that it stays where the density
    /// is (and, by [`Placement::vector`], to a velocity's vectors).
    pub placement: Placement,
}

/// What a vdb density's `up` and `transform` do after the file's map, before
/// `fit`: `world' = translate + scale * (R_rotate * (R_up * world))`. Refuses
/// rotations that are not finite, and scales that are zero or not finite,
/// naming the key and the value.
pub fn placement(desc: &VdbDesc) -> Result<Placement, SceneError> {
    let up = match desc.up {
        UpAxis::Y => DMat3::IDENTITY,
        UpAxis::Z => rotation_xyz_deg([-90.0, 0.0, 0.0]),
    };
    let Some(t) = &desc.transform else { return Ok(Placement::rotation(up)) };
    if !t.rotate.iter().all(|d| d.is_finite()) {
        return Err(SceneError::invalid(
            "medium.density.transform.rotate",
            t.rotate,
            "must be finite degrees about x, y and z",
        ));
    }
    let scale = DVec3::from_array(t.scale.0);
    let translate = DVec3::from_array(t.translate);
    if !scale.is_finite() || !translate.is_finite() || scale.cmpeq(DVec3::ZERO).any() {
        return Err(SceneError::invalid(
            "medium.density.transform",
            (t.scale.0, t.translate),
            "scale must be finite and non-zero, translate finite",
        ));
    }
    let turn = Placement::rotation(rotation_xyz_deg(t.rotate) * up);
    Ok(turn.then(&Placement::scale_translate(scale, translate)))
}

/// Reads the grid a vdb density names (`key` is the scene key of the grid
/// name, for messages) and places it by the file's transform and `desc`.
pub(crate) fn read_grid(
    file: &VdbFile,
    path: &std::path::Path,
    grid: Option<&str>,
    key: &'static str,
) -> Result<(crate::vdb::VdbGrid, GridChoice), SceneError> {
    let vdb_err = |source| match source {
        // A vector grid (a velocity) is neither a density nor an emission:
        // say which grids can be.
        crate::vdb::VdbError::NotFloat { name, type_name } => {
            let scalar: Vec<String> =
                file.grids().iter().filter(|g| g.kind != ValueKind::Other).map(|g| format!("{:?}", g.name)).collect();
            SceneError::invalid(
                key,
                name,
                format!(
                    "is a {type_name} in {}, not a scalar float grid; the file's scalar grids are: {}",
                    path.display(),
                    if scalar.is_empty() { "none".into() } else { scalar.join(", ") }
                ),
            )
        }
        source => SceneError::Vdb { key, path: path.to_owned(), source },
    };
    let (info, choice) = file.choose(grid).map_err(vdb_err)?;
    let name = info.name.clone();
    let g = file.read_grid(&name).map_err(vdb_err)?;
    Ok((g, choice))
}

/// Loads `desc` from `assets` (no cache).
pub fn load(desc: &VdbDesc, assets: &AssetSource) -> Result<VdbDensity, SceneError> {
    let (path, file) = crate::assets::load_vdb(assets, &desc.path, "medium.density.path")?;
    let (g, choice) = read_grid(&file, &path, desc.grid.as_deref(), "medium.density.grid")?;
    let mut placement = placement(desc)?;
    let transform = Placement::from(g.transform).then(&placement);
    let sparse = SparseGrid::from_tree(&g.tree, transform)
        .map_err(|source| SceneError::Sparse { path: path.clone(), source })?;
    let sparse = if desc.fit {
        let Some((lo, hi)) = sparse.world_bounds() else {
            return Err(SceneError::invalid(
                "medium.density.fit",
                true,
                format!("grid {:?} has no active voxels to fit", g.name),
            ));
        };
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
        let s = 2.0 / (hi - lo).max_element();
        let t = -(lo + hi) * 0.5 * s;
        let fit = Placement::scale_translate(DVec3::splat(s), t);
        placement = placement.then(&fit);
        sparse
            .with_placement(transform.then(&fit))
            .map_err(|source| SceneError::Sparse { path: path.clone(), source })?
    } else {
        sparse
    };
    let scale = desc.scale;
    if !scale.is_finite() || !(0.0..=MAX_VALUE).contains(&scale) {
        return Err(SceneError::invalid(
            "medium.density.scale",
            scale,
            format!("must be finite and in [0, {MAX_VALUE}]"),
        ));
    }
    let sparse = sparse.scaled(scale as f32);
    if !sparse.max_value().is_finite() || sparse.max_value() > crate::limits::MAX_DENSITY {
        return Err(SceneError::invalid(
            "medium.density.scale",
            scale,
            format!("scales the grid's largest value {} beyond the density limit", sparse.max_value()),
        ));
    }
    let why = match choice {
        GridChoice::Named => "as named",
        GridChoice::Density => "the grid named \"density\"",
        GridChoice::FirstFloat => "no grid is named \"density\": the first float grid",
    };
    let st = sparse.stats();
    let mut report = format!(
        "{}: grid {:?} ({why}; {}, {} active voxels, {} bricks, {:.2} MB)",
        path.display(),
        g.name,
        g.kind.name(),
        st.active_voxels,
        st.bricks,
        st.bytes as f64 / 1e6
    );
    if st.clamped_values > 0 {
        report.push_str(&format!("; {} negative or NaN values read as 0", st.clamped_values));
    }
    Ok(VdbDensity { grid: Arc::new(sparse), path, scene_path: desc.path.clone(), name: g.name, report, placement })
}

/// The grid an emission table names, read from its own `path` or from the
/// density's file, placed like the density, and the [`Emission`] it drives.
pub fn load_emission(
    desc: &EmissionDesc,
    density: Option<&VdbDensity>,
    assets: &AssetSource,
) -> Result<Emission, SceneError> {
    let no_grid = || SceneError::invalid("medium.emission", "constant", "has no grid");
    let Some((grid, path)) = desc.grid() else { return Err(no_grid()) };
    let (file_path, file) = match (path, density) {
        (Some(p), _) => crate::assets::load_vdb(assets, p, "medium.emission.path")?,
        (None, Some(d)) => crate::assets::load_vdb(assets, &d.scene_path, "medium.density.path")?,
        (None, None) => {
            return Err(SceneError::invalid(
                "medium.emission.grid",
                grid,
                "names a grid of the density's OpenVDB file, but the density is not a vdb: give medium.emission.path",
            ));
        }
    };
    let (g, _) = read_grid(&file, &file_path, Some(grid), "medium.emission.grid")?;
    let placement = density.map_or(Placement::IDENTITY, |d| d.placement);
    let sparse = SparseGrid::from_tree(&g.tree, Placement::from(g.transform).then(&placement))
        .map_err(|source| SceneError::Sparse { path: file_path.clone(), source })?;
    if !sparse.max_value().is_finite() {
        return Err(SceneError::invalid("medium.emission.grid", grid, "holds infinite values"));
    }
    let sparse = Arc::new(sparse);
    let value = |key: &str, v: f64| -> Result<f32, SceneError> {
        if v.is_finite() && v.abs() <= MAX_VALUE {
            Ok(v as f32)
        } else {
            Err(SceneError::invalid(key, v, format!("must be finite with magnitude <= {MAX_VALUE}")))
        }
    };
    Ok(match desc {
        EmissionDesc::Blackbody(b) => {
            let scale = value("medium.emission.scale", b.scale)?;
            let offset = value("medium.emission.offset", b.offset)?;
            let intensity = value("medium.emission.intensity", b.intensity)?;
            if intensity < 0.0 {
                return Err(SceneError::invalid("medium.emission.intensity", b.intensity, "must be >= 0"));
            }
            // The hottest temperature the grid can give (values are >= 0 and the
            // map is affine, so it is at one end of the stored range).
            let t_max = ((sparse.max_value() - offset) * scale).max((0.0 - offset) * scale);
            let table = Arc::new(BlackbodyTable::new(t_max));
            Emission::Blackbody { temperature: sparse, scale, offset, intensity, table }
        }
        EmissionDesc::GridScale(gs) => {
            let color = super::checks::rgb("medium.emission.color", &gs.color)?;
            Emission::GridScale { grid: sparse, color }
        }
        EmissionDesc::Constant(_) => return Err(no_grid()),
    })
}
