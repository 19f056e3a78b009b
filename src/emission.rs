//! Emission fields: the emitted radiance Le(x) that adds sigma_a(x) * Le(x) per
//! unit length along a ray (the conventions' emission term, Le now varying in
//! space).
//!
//! How it works: a constant Le costs nothing beyond a multiply; a blackbody
//! emission looks up a temperature grid (a [`SparseGrid`] of an OpenVDB file),
//! maps its value to kelvin (`T = (value - offset) * scale`) and reads the
//! [`BlackbodyTable`] (linear in T, the GPU reads the same table); a grid-scale
//! emission multiplies a colour by a grid's value. Both integrators evaluate
//! Le where they evaluate sigma_a: at every ray-march sample, and at every
//! tentative collision of volpath.

use crate::blackbody::BlackbodyTable;
use crate::density::SparseGrid;
use glam::Vec3;
use std::sync::Arc;

/// Which kind of emission a scene has (for the kernel's specialisation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum EmissionKind {
    /// The same Le everywhere.
    #[default]
    Constant,
    /// Le from a temperature grid through the blackbody table.
    Blackbody,
    /// Le = colour times a grid's value.
    GridScale,
}

impl EmissionKind {
    /// Every kind.
    pub const ALL: [Self; 3] = [Self::Constant, Self::Blackbody, Self::GridScale];
}

/// The emitted radiance of a medium.
#[derive(Clone, Debug)]
pub enum Emission {
    /// The same Le everywhere.
    Constant(Vec3),
    /// Blackbody radiation of a temperature grid.
    Blackbody {
        /// The temperature grid (grid units).
        temperature: Arc<SparseGrid>,
        /// Kelvin per grid unit.
        scale: f32,
        /// Subtracted from the value before `scale`.
        offset: f32,
        /// Multiplies the table's radiance.
        intensity: f32,
        /// Radiance per kelvin, linear sRGB.
        table: Arc<BlackbodyTable>,
    },
    /// A colour scaled by a grid.
    GridScale {
        /// The grid.
        grid: Arc<SparseGrid>,
        /// Le where the grid is 1.
        color: Vec3,
    },
}

impl Emission {
    /// Le at world point `p`.
    #[inline]
    pub fn radiance(&self, p: Vec3) -> Vec3 {
        match self {
            Self::Constant(le) => *le,
            Self::Blackbody { temperature, scale, offset, intensity, table } => {
                table.lookup((temperature.lookup(p) - offset) * scale) * *intensity
            }
            Self::GridScale { grid, color } => *color * grid.lookup(p),
        }
    }

    /// The kind, for the kernel's specialisation.
    pub fn kind(&self) -> EmissionKind {
        match self {
            Self::Constant(_) => EmissionKind::Constant,
            Self::Blackbody { .. } => EmissionKind::Blackbody,
            Self::GridScale { .. } => EmissionKind::GridScale,
        }
    }

    /// The grid the emission reads, if any.
    pub fn grid(&self) -> Option<&Arc<SparseGrid>> {
        match self {
            Self::Constant(_) => None,
            Self::Blackbody { temperature, .. } => Some(temperature),
            Self::GridScale { grid, .. } => Some(grid),
        }
    }

    /// The constant factor of Le: the constant itself, the blackbody intensity
    /// (grey) or the grid-scale colour (what the GPU multiplies its lookup by).
    pub fn factor(&self) -> Vec3 {
        match self {
            Self::Constant(le) => *le,
            Self::Blackbody { intensity, .. } => Vec3::splat(*intensity),
            Self::GridScale { color, .. } => *color,
        }
    }
}
