//! Bakes: a procedural density sampled into a grid, and the light depth
//! (optical depth toward the light per unit extinction) at voxel centres, each
//! kept in a [`BakeCache`] so that a rebuild with the same inputs reuses it.

use crate::camera::Ray;
use crate::density::{self, Density, DensityField, Grid, NoiseDensity, optical_depth};
use crate::medium::majorant::MajorantGrid;
use crate::scene::DensityDesc;
use crate::shape::Shape;
use glam::Vec3;
use std::sync::Arc;

/// What a baked density grid depends on.
#[derive(Clone, Debug, PartialEq)]
struct DensityKey {
    noise: crate::scene::NoiseDesc,
    shape: Shape,
    res: u32,
}

/// Which density a bake is of: the scene's description, the frame of a
/// sequence or simulation (its density differs per frame), and the asset
/// source (debug-printed) that a relative path is resolved against (two scene
/// folders may both name `smoke.vdb`).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct DensityId {
    /// The density as the scene describes it (a sequence's frame file).
    pub desc: DensityDesc,
    /// The frame shown, for a sequence or a simulation.
    pub frame: Option<i64>,
    /// The asset source, debug-printed.
    pub assets: String,
}

/// What a baked light-depth grid depends on (not sigma: it stores optical depth
/// per unit extinction).
#[derive(Clone, Debug, PartialEq)]
struct LightKey {
    density: DensityId,
    bake_density: u32,
    shape: Shape,
    dir_to_light: [f32; 3],
    light_steps: u32,
    res: u32,
}

/// What a majorant grid depends on (not sigma: it bounds the density).
#[derive(Clone, Debug, PartialEq)]
struct MajorantKey {
    density: DensityId,
    bake_density: u32,
    shape: Shape,
    res: u32,
    /// How far motion blur widens each cell (bits of the three f32s).
    reach: [u32; 3],
}

/// What the dense copy of a sparse grid depends on (`auto_bake`).
#[derive(Clone, Debug, PartialEq)]
struct DenseKey {
    density: DensityId,
    shape: Shape,
}

/// Grids baked by earlier builds, reused by [`RenderScene::build_cached`].
#[derive(Clone, Debug, Default)]
pub struct BakeCache {
    density: Option<(DensityKey, Arc<Grid>)>,
    light: Option<(LightKey, Arc<Grid>)>,
    majorant: Option<(MajorantKey, Arc<MajorantGrid>)>,
    /// The dense copy of a sparse grid (None inside: too large to make).
    dense: Option<(DenseKey, Option<Arc<Grid>>)>,
    /// The vdb density last read, with its description and the asset source
    /// (debug-printed) it was resolved against.
    vdb: Option<((crate::scene::VdbDesc, String), super::vdb::VdbDensity)>,
    /// The velocity of the vdb density last built (read or not yet), keyed
    /// by its density's description and asset source (debug-printed), like
    /// `vdb`, and the bits of `render.velocity_scale`.
    velocity: Option<((crate::scene::VdbDesc, String, u32), super::LazyVelocity)>,
    /// The grid-driven emission last built, with what it depends on.
    emission: Option<(EmissionKey, crate::emission::Emission)>,
    /// The last sequence fit (scale, translate), keyed by the sequence's
    /// description and range (see `sequence::fit_of_frames`).
    sequence_fit: Option<(String, (glam::DVec3, glam::DVec3))>,
    /// The smoke solver of a simulation scene, shared by this cache's clones.
    smoke: super::smoke::SmokeSlot,
}

/// What a grid-driven emission depends on: its description, the vdb density
/// it is placed by, and the asset source (debug-printed).
type EmissionKey = (crate::scene::EmissionDesc, Option<crate::scene::VdbDesc>, String);

/// Optical depth per unit sigma_t from each voxel centre of a grid over the
/// shape's bounds toward the light, by `light_steps` midpoint samples.
pub fn bake_light_depth(
    density: &(impl DensityField + ?Sized),
    shape: Shape,
    dir_to_light: Vec3,
    light_steps: u32,
    res: u32,
) -> Grid {
    let (lo, hi) = shape.bounds();
    let field = LightDepth { density, shape, dir_to_light, light_steps };
    density::bake_grid(&field, lo, hi, res)
}

struct LightDepth<'a, D: ?Sized> {
    density: &'a D,
    shape: Shape,
    dir_to_light: Vec3,
    light_steps: u32,
}

impl<D: DensityField + ?Sized> DensityField for LightDepth<'_, D> {
    fn density(&self, p: Vec3) -> f32 {
        let ray = Ray { origin: p, dir: self.dir_to_light };
        // From outside the shape the ray may still cross it: integrate the crossing.
        let Some((t0, t1)) = self.shape.intersect(&ray) else {
            return 0.0;
        };
        optical_depth(self.density, &ray, t0, t1, self.light_steps, None)
    }
}

/// What a light-depth bake is asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LightBake {
    /// Unit vector toward the light.
    pub dir_to_light: Vec3,
    /// Midpoint samples per light ray.
    pub light_steps: u32,
    /// Resolution along the longest axis.
    pub res: u32,
}

impl BakeCache {
    /// `noise` sampled at the voxel centres of a `res` grid over `shape`'s bounds,
    /// reused when the same bake was made last.
    pub(super) fn density_grid(&mut self, noise: &NoiseDensity, shape: Shape, res: u32) -> Arc<Grid> {
        let key = DensityKey { noise: noise.desc().clone(), shape, res };
        match &self.density {
            Some((k, g)) if *k == key => g.clone(),
            _ => {
                let (lo, hi) = shape.bounds();
                let g = Arc::new(density::bake_grid(noise, lo, hi, res));
                self.density = Some((key, g.clone()));
                g
            }
        }
    }

    /// The dense copy of `sparse` (the density `id`) over `shape`, or None
    /// where none is made ([`super::auto_bake::dense_copy`]), reused when the
    /// same was asked last.
    pub(super) fn dense_copy(
        &mut self,
        id: &DensityId,
        sparse: &crate::density::SparseGrid,
        shape: Shape,
    ) -> Option<Arc<Grid>> {
        let key = DenseKey { density: id.clone(), shape };
        match &self.dense {
            Some((k, g)) if *k == key => g.clone(),
            _ => {
                let g = super::auto_bake::dense_copy(sparse, shape).map(Arc::new);
                self.dense = Some((key, g.clone()));
                g
            }
        }
    }

    /// The light depth of `density` (built from the density `id` and
    /// `bake_density`), reused when the same bake was made last.
    pub(super) fn light_depth(
        &mut self,
        id: &DensityId,
        bake_density: u32,
        density: &Density,
        shape: Shape,
        light: LightBake,
    ) -> Arc<Grid> {
        let key = LightKey {
            density: id.clone(),
            bake_density,
            shape,
            dir_to_light: light.dir_to_light.to_array(),
            light_steps: light.light_steps,
            res: light.res,
        };
        match &self.light {
            Some((k, g)) if *k == key => g.clone(),
            _ => {
                let g = Arc::new(bake_light_depth(density, shape, light.dir_to_light, light.light_steps, light.res));
                self.light = Some((key, g.clone()));
                g
            }
        }
    }

    /// Uses `other`'s smoke solver from now on (the viewer's preview and full
    /// caches step one solver: a frame is the same whatever the render settings).
    pub fn share_smoke_with(&mut self, other: &BakeCache) {
        self.smoke = other.smoke.clone();
    }

    /// The slot of the smoke solver.
    pub(super) fn smoke_slot(&self) -> super::smoke::SmokeSlot {
        self.smoke.clone()
    }

    /// The fit of a sequence's frames cached under `key`.
    pub(super) fn sequence_fit(&self, key: &str) -> Option<(glam::DVec3, glam::DVec3)> {
        self.sequence_fit.as_ref().filter(|(k, _)| k == key).map(|(_, f)| *f)
    }

    /// Keeps a sequence's fit under `key`.
    pub(super) fn set_sequence_fit(&mut self, key: String, fit: (glam::DVec3, glam::DVec3)) {
        self.sequence_fit = Some((key, fit));
    }

    /// Hands in a frame loaded elsewhere (the viewer's frame cache): the vdb
    /// density of `desc` and, when given, the emission `emission_desc` builds
    /// from it and the velocity read at a `render.velocity_scale`, as if the
    /// last build had read them.
    pub fn preload_vdb(
        &mut self,
        desc: &crate::scene::VdbDesc,
        assets: &crate::assets::AssetSource,
        density: super::vdb::VdbDensity,
        emission: Option<(&crate::scene::EmissionDesc, crate::emission::Emission)>,
        velocity: Option<(f32, super::LazyVelocity)>,
    ) {
        self.vdb = Some(((desc.clone(), format!("{assets:?}")), density));
        if let Some((scale, v)) = velocity {
            self.velocity = Some(((desc.clone(), format!("{assets:?}"), scale.to_bits()), v));
        }
        if let Some((e, built)) = emission {
            self.emission = Some(((e.clone(), Some(desc.clone()), format!("{assets:?}")), built));
        }
    }

    /// The vdb density `desc` from `assets`, reused when the same was read last.
    pub(super) fn vdb(
        &mut self,
        desc: &crate::scene::VdbDesc,
        assets: &crate::assets::AssetSource,
    ) -> Result<super::vdb::VdbDensity, crate::error::SceneError> {
        let key = (desc.clone(), format!("{assets:?}"));
        match &self.vdb {
            Some((k, v)) if *k == key => Ok(v.clone()),
            _ => {
                let v = super::vdb::load(desc, assets)?;
                self.vdb = Some((key, v.clone()));
                Ok(v)
            }
        }
    }

    /// The velocity of the vdb density `density` (described by `desc`), its
    /// values times `scale`, read on first use; the same one (read or not)
    /// when the same was asked last.
    pub(super) fn velocity(
        &mut self,
        desc: &crate::scene::VdbDesc,
        density: &super::vdb::VdbDensity,
        assets: &crate::assets::AssetSource,
        scale: f32,
    ) -> super::LazyVelocity {
        let key = (desc.clone(), format!("{assets:?}"), scale.to_bits());
        match &self.velocity {
            Some((k, v)) if *k == key => v.clone(),
            _ => {
                let v = super::LazyVelocity::new(density, assets, scale);
                self.velocity = Some((key, v.clone()));
                v
            }
        }
    }

    /// The grid-driven emission `desc` (placed like `density`), reused when the
    /// same was built last.
    pub(super) fn emission(
        &mut self,
        desc: &crate::scene::EmissionDesc,
        density: Option<&super::vdb::VdbDensity>,
        assets: &crate::assets::AssetSource,
    ) -> Result<crate::emission::Emission, crate::error::SceneError> {
        let density_desc = self.vdb.as_ref().filter(|_| density.is_some()).map(|((d, _), _)| d.clone());
        let key = (desc.clone(), density_desc, format!("{assets:?}"));
        match &self.emission {
            Some((k, e)) if *k == key => Ok(e.clone()),
            _ => {
                let e = super::vdb::load_emission(desc, density, assets)?;
                self.emission = Some((key, e.clone()));
                Ok(e)
            }
        }
    }

    /// The majorant grid of `density` (built from the density `id` and
    /// `bake_density`) with `cells.0` cells along the longest axis, each
    /// widened by the motion-blur reach `cells.1`
    /// ([`MajorantGrid::build_widened`]), reused when the same grid was built
    /// last; `None` for a constant density.
    pub(super) fn majorant(
        &mut self,
        id: &DensityId,
        bake_density: u32,
        density: &Density,
        shape: Shape,
        (res, reach): (u32, Vec3),
    ) -> Option<Arc<MajorantGrid>> {
        let reach_bits = reach.to_array().map(f32::to_bits);
        let key = MajorantKey { density: id.clone(), bake_density, shape, res, reach: reach_bits };
        match &self.majorant {
            Some((k, g)) if *k == key => Some(g.clone()),
            _ => {
                let g = Arc::new(MajorantGrid::build_widened(density, shape, res, reach)?);
                self.majorant = Some((key, g.clone()));
                Some(g)
            }
        }
    }
}
