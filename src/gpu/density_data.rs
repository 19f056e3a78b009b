//! The GPU's density buffer: everything a shader looks up per point of the
//! medium, packed into one storage buffer (bound twice: as `f32` values and as
//! `u32` words for the sparse grids' tables).
//!
//! How it works: [`DensitySources`] names what the scene has (a dense grid, a
//! sparse density, an emission grid, a blackbody table); [`layout`] decides
//! where each goes, in this order: the dense grid at offset 0 (x fastest, as
//! `density/grid.wgsl` reads it), then each sparse grid's top table, chunk table and
//! bricks (`density/sparse.wgsl`), then the table's `[r, g, b, 0]` entries, then
//! motion blur's three velocity component grids (last, so that a scene without
//! motion has the layout it always had). The scene
//! uniform ([`super::scene_params`]) takes its offsets from the same layout,
//! so the two cannot disagree.

use super::gpu_types::SparseParams;
use crate::blackbody::BlackbodyTable;
use crate::density::velocity::VelocityField;
use crate::density::{Density, Grid, SparseGrid};
use crate::emission::Emission;
use crate::render_scene::RenderScene;
use std::sync::Arc;

/// What the density buffer holds for a scene.
#[derive(Clone, Debug, Default)]
pub(crate) struct DensitySources {
    grid: Option<Arc<Grid>>,
    sparse: Option<Arc<SparseGrid>>,
    emission: Option<Arc<SparseGrid>>,
    table: Option<Arc<BlackbodyTable>>,
    /// Motion blur's velocity: its three component grids, after the table.
    velocity: Option<Arc<VelocityField>>,
}

fn same<T>(a: &Option<Arc<T>>, b: &Option<Arc<T>>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => Arc::ptr_eq(a, b),
        (None, None) => true,
        _ => false,
    }
}

impl DensitySources {
    /// The sources of `scene`.
    pub(crate) fn of(scene: &RenderScene) -> Self {
        let m = &scene.medium;
        let (emission, table) = match &m.emission {
            Some(Emission::Blackbody { temperature, table, .. }) => (Some(temperature.clone()), Some(table.clone())),
            Some(Emission::GridScale { grid, .. }) => (Some(grid.clone()), None),
            _ => (None, None),
        };
        Self {
            grid: match &m.density {
                Density::Grid(g) => Some(g.clone()),
                _ => None,
            },
            sparse: match &m.density {
                Density::Sparse(g) => Some(g.clone()),
                _ => None,
            },
            emission,
            table,
            velocity: m.motion.as_ref().map(|mo| mo.velocity.clone()),
        }
    }

    /// Whether both name the same data (the buffer can stay).
    pub(crate) fn same_as(&self, other: &Self) -> bool {
        same(&self.grid, &other.grid)
            && same(&self.sparse, &other.sparse)
            && same(&self.emission, &other.emission)
            && same(&self.table, &other.table)
            && same(&self.velocity, &other.velocity)
    }

    /// A short description for size errors.
    pub(crate) fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(g) = &self.grid {
            let r = g.resolution();
            parts.push(format!("a {} x {} x {} density grid", r.x, r.y, r.z));
        }
        for (what, g) in [("sparse density", &self.sparse), ("emission grid", &self.emission)] {
            if let Some(g) = g {
                parts.push(format!("a {what} of {} bricks", g.stats().bricks));
            }
        }
        if parts.is_empty() { "the density data".into() } else { parts.join(" and ") }
    }
}

/// Where each part starts, in 4-byte words.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Layout {
    /// The sparse density.
    pub sparse: SparseParams,
    /// The emission grid.
    pub emission: SparseParams,
    /// The blackbody table.
    pub table_offset: u32,
    /// The velocity's component grids (motion blur).
    pub velocity: [SparseParams; 3],
    /// Words in all.
    pub words: u64,
}

/// A sparse grid's parameters with its arrays starting at `*at`, which moves past them.
fn sparse_params(g: &SparseGrid, at: &mut u64) -> SparseParams {
    let (top, chunks, bricks) = g.arrays();
    let (origin, dims) = g.table_box();
    let (m, offset) = g.index_from_world();
    let top_offset = *at;
    let chunk_offset = top_offset + top.len() as u64;
    let brick_offset = chunk_offset + chunks.len() as u64;
    *at = brick_offset + bricks.len() as u64;
    // Offsets beyond u32 are refused by the size check before any upload (the
    // buffer limit is far below 16 GiB), so the truncation never shows.
    SparseParams {
        index_row_x: m.row(0).to_array(),
        background: g.background(),
        index_row_y: m.row(1).to_array(),
        top_offset: top_offset as u32,
        index_row_z: m.row(2).to_array(),
        chunk_offset: chunk_offset as u32,
        index_offset: offset.to_array(),
        brick_offset: brick_offset as u32,
        chunk_origin: origin.to_array(),
        chunk_dims: dims.to_array(),
        ..SparseParams::default()
    }
}

/// The layout of `sources`.
pub(crate) fn layout(sources: &DensitySources) -> Layout {
    let mut at = sources.grid.as_ref().map_or(0, |g| g.voxel_count() as u64);
    let sparse = sources.sparse.as_deref().map(|g| sparse_params(g, &mut at)).unwrap_or_default();
    let emission = sources.emission.as_deref().map(|g| sparse_params(g, &mut at)).unwrap_or_default();
    let table_offset = at as u32;
    if let Some(t) = &sources.table {
        at += 4 * t.entries().len() as u64;
    }
    let mut velocity = [SparseParams::default(); 3];
    if let Some(v) = &sources.velocity {
        for (p, g) in velocity.iter_mut().zip(v.parts().0) {
            *p = sparse_params(g, &mut at);
        }
    }
    // A buffer is never empty (wgpu refuses zero-sized bindings).
    Layout { sparse, emission, table_offset, velocity, words: at.max(4) }
}

/// The buffer's contents, laid out as [`layout`] says.
pub(crate) fn pack(sources: &DensitySources) -> Vec<f32> {
    let l = layout(sources);
    let mut out = Vec::with_capacity(l.words as usize);
    if let Some(g) = &sources.grid {
        out.extend(g.to_linear());
    }
    for g in [&sources.sparse, &sources.emission].into_iter().flatten() {
        let (top, chunks, bricks) = g.arrays();
        // Table entries travel as the bit patterns of f32 and are read back as
        // u32 through the second binding: no float arithmetic touches them.
        out.extend(top.iter().map(|&w| f32::from_bits(w)));
        out.extend(chunks.iter().map(|&w| f32::from_bits(w)));
        out.extend_from_slice(bricks);
    }
    if let Some(t) = &sources.table {
        out.extend(t.entries().iter().flatten());
    }
    for g in sources.velocity.iter().flat_map(|v| v.parts().0) {
        let (top, chunks, bricks) = g.arrays();
        out.extend(top.iter().chain(chunks).map(|&w| f32::from_bits(w)));
        out.extend_from_slice(bricks);
    }
    out.resize(l.words as usize, 0.0);
    out
}
