//! `volscope info FILE.vdb` (what an OpenVDB file holds: scalar grids read
//! whole, vector grids with their class and vector type, and the roles
//! guessed from the names, [`volscope::vdb::roles`]) and `volscope convert
//! FILE.vdb --out FILE.vol` (a grid resampled into a Mitsuba `.vol` for other
//! renderers).

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::UVec3;
use std::path::PathBuf;
use volscope::density::{SparseGrid, vol_file};
use volscope::vdb::{ValueKind, VdbFile, roles};

/// Arguments of `volscope info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The OpenVDB file.
    #[arg(value_name = "FILE.vdb")]
    file: PathBuf,
}

/// Arguments of `volscope convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The OpenVDB file.
    #[arg(value_name = "FILE.vdb")]
    file: PathBuf,
    /// The float grid to convert; default "density", else the first float grid.
    #[arg(long)]
    grid: Option<String>,
    /// Output Mitsuba `.vol` file.
    #[arg(long, short, value_name = "FILE.vol")]
    out: PathBuf,
    /// Voxels along the longest axis; default: the grid's own voxels (the
    /// active box widened by one voxel, so its values fall at the .vol's cell
    /// centres).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=1024))]
    res: Option<u32>,
    /// Replace FILE if it exists.
    #[arg(long)]
    force: bool,
}

pub fn info(a: InfoArgs) -> Result<()> {
    let f = VdbFile::open(&a.file)?;
    println!(
        "{}: OpenVDB format {}, written by library {}.{}, {} grid(s)",
        a.file.display(),
        f.format_version,
        f.library_version.0,
        f.library_version.1,
        f.grids().len()
    );
    for g in f.grids() {
        println!("grid {:?}: {}", g.name, g.type_name);
        if let Some(p) = &g.instance_parent {
            println!("  instance of {p:?}");
        }
        if g.kind == ValueKind::Other {
            match g.vec3_kind() {
                Some(_) => print_vec3(&f, &g.name),
                None => println!("  not a scalar float grid: not read"),
            }
            continue;
        }
        let grid = match f.read_grid(&g.name) {
            Ok(grid) => grid,
            Err(e) => {
                println!("  cannot be read: {e}");
                continue;
            }
        };
        let t = grid.transform;
        let tree = &grid.tree;
        println!("  values: {} ({}), background {}", g.kind.name(), grid.compression.describe(), tree.background);
        println!(
            "  active voxels: {} ({} leaves, {} tiles)",
            tree.active_voxel_count(),
            tree.leaves.len(),
            tree.tiles.len()
        );
        match tree.active_index_bounds() {
            Some((lo, hi)) => {
                let (wl, wh) = (t.index_to_world(lo.as_dvec3()), t.index_to_world(hi.as_dvec3()));
                println!("  index bounds: {lo} .. {hi} (inclusive)");
                println!("  world bounds of the voxel centres: {} .. {}", wl.min(wh), wl.max(wh));
            }
            None => println!("  no active voxels"),
        }
        let (lo, hi) = tree.value_range();
        println!("  value range: {lo} .. {hi}");
        println!("  transform: {} (world = index * {} + {})", t.map_type, t.scale, t.translation);
    }
    print_roles(&f);
    Ok(())
}

/// The `info` lines of the roles guessed from the grids' names (what `volscope
/// view FILE.vdb` applies), and the emission's mapping to kelvin.
fn print_roles(f: &VdbFile) {
    let guess = roles::guess_roles(f.grids());
    let writer = match guess.writer {
        roles::Writer::Blender => " (Blender's Mantaflow: the file has a \"shadow\" grid)",
        roles::Writer::Other => "",
    };
    println!("roles guessed from the names{writer}:");
    for line in guess.lines() {
        println!("  {line}");
    }
    if let Some(e) = &guess.emission {
        let hottest = f.read_grid(&e.grid).map_or(0.0, |g| g.tree.value_range().1);
        let b = volscope::grid_scene::guessed_blackbody(e, hottest);
        println!(
            "  emission: blackbody from {:?}, T = (value - {}) * {} K, intensity {}",
            b.grid, b.offset, b.scale, b.intensity
        );
    }
}

/// The `info` lines of a vector grid: class, vector type, counts, bounds, map.
fn print_vec3(f: &VdbFile, name: &str) {
    let g = match f.read_vec3_grid(name) {
        Ok(g) => g,
        Err(e) => {
            println!("  not a scalar float grid; a vector grid that cannot be read: {e}");
            return;
        }
    };
    let staggered = if g.staggered { ", staggered" } else { ", cell-centred" };
    println!(
        "  not a scalar float grid: a vector grid of {} components ({}), class {:?}, vector type {:?}{staggered}",
        g.kind.name(),
        g.compression.describe(),
        g.class.name(),
        g.vector_type.name()
    );
    let t = &g.tree;
    println!(
        "  active voxels: {} ({} leaves, {} tiles), background {:?}",
        t.active_voxel_count(),
        t.leaves.len(),
        t.tiles.len(),
        t.background
    );
    match t.active_index_bounds() {
        Some((lo, hi)) => println!("  index bounds: {lo} .. {hi} (inclusive)"),
        None => println!("  no active voxels"),
    }
    let m = g.transform;
    println!("  transform: {} (world = index * {} + {})", m.map_type, m.scale, m.translation);
}

pub fn convert(a: ConvertArgs) -> Result<()> {
    super::check_output(&a.out, a.force, Some("vol"))?;
    let f = VdbFile::open(&a.file)?;
    let (info, _) = f.choose(a.grid.as_deref()).with_context(|| format!("choosing a grid of {}", a.file.display()))?;
    let name = info.name.clone();
    let g = f.read_grid(&name).with_context(|| format!("reading grid {name:?} of {}", a.file.display()))?;
    let sparse = SparseGrid::from_tree(&g.tree, g.transform).with_context(|| format!("grid {name:?}"))?;
    let Some((lo, hi)) = sparse.world_bounds() else {
        bail!("grid {name:?} of {} has no active voxels: nothing to convert", a.file.display());
    };
    // The .vol's cells are centred on the VDB's voxels when res is the grid's
    // own: the box runs half a voxel beyond the widened active box.
    let scale = g.transform.scale.abs().as_vec3();
    let (min, max) = (lo - 0.5 * scale, hi + 0.5 * scale);
    let own = ((max - min) / scale).round().as_uvec3().max(UVec3::splat(2));
    let res = match a.res {
        None => own,
        Some(r) => {
            let e = max - min;
            let l = e.max_element();
            (e / l * r as f32).round().as_uvec3().max(UVec3::splat(2))
        }
    };
    let what = match a.res {
        Some(r) => format!("grid {name:?} at --res {r}"),
        None => format!("grid {name:?} at its own voxel size"),
    };
    super::check_vol_size(res, &what)?;
    let grid = sparse.resample(res, min, max);
    // The error names the file.
    vol_file::write_vol(&a.out, &grid, a.force)?;
    eprintln!(
        "wrote {} (grid {name:?}, {} x {} x {} voxels over {min} .. {max}); place it with volume.min/max = these corners",
        a.out.display(),
        res.x,
        res.y,
        res.z
    );
    Ok(())
}
