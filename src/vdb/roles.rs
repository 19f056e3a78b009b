//! Grid roles guessed from names: which grid of an OpenVDB file is the density,
//! which one drives the emission (by blackbody or by colour), and which ones a
//! scene does not use, each with the reason, for a file opened alone
//! ([`crate::grid_scene`]), `volscope info` and the viewer's grid table.
//!
//! How it works: only the grid list is read (names and tree types). A name
//! matches a word of a list when the whole name, or one of its parts split at
//! anything that is not a letter or digit (`smoke_density`, `flame.0`), equals
//! the word, ignoring case. Earlier words in a list win over later ones, then
//! file order. Vector grids (and every tree that is not a scalar float),
//! grids named `vel*`, and `shadow` (Blender's own light cache, never a
//! density) are never given a role.
//!
//! - **Density:** the first match of [`DENSITY_NAMES`]; without one, the first
//!   scalar grid left, so a file with float grids always gets a density.
//! - **Emission, by blackbody:** the file is taken as **Blender's** (Mantaflow)
//!   when it has a grid named `shadow`: no other common tool writes that name, and
//!   Mantaflow's files carry no file metadata to tell them by (a cache written
//!   by Blender 3.4.1 has none; its grids' `file_base_resolution` and
//!   `file_voxel_size` are Mantaflow's too, but only string metadata is kept by
//!   this reader). For Blender the emission is its flame grid
//!   ([`FLAME_NAMES`]): Blender's Principled Volume reads a smoke domain's
//!   "temperature" attribute from the flame (Cycles' and EEVEE's fluid attribute
//!   code), not from the cache's `temperature` grid, which is Mantaflow's
//!   normalised heat and stays unused. For any other file, the first match of
//!   [`TEMPERATURE_NAMES`], else of [`FLAME_NAMES`].
//! - **Emission, by colour:** never guessed (a grid's colour is a choice); the
//!   viewer's grid table sets it.
//!
//! The mapping from values to kelvin is the scene's choice
//! ([`crate::scene::BlackbodyDesc`]'s constructors; [`crate::grid_scene`] picks
//! one from [`EmissionGuess`]).

use super::{GridInfo, ValueKind};
use std::fmt;

/// Names of a density, in priority order.
pub const DENSITY_NAMES: [&str; 3] = ["density", "smoke", "dens"];
/// Names of a temperature, in priority order.
pub const TEMPERATURE_NAMES: [&str; 3] = ["temperature", "heat", "temp"];
/// Names of a flame mask (0 to about 1), in priority order.
pub const FLAME_NAMES: [&str; 3] = ["flame", "flames", "fire"];
/// Blender's light cache: its presence marks a file written by Mantaflow.
pub const BLENDER_SHADOW: &str = "shadow";

/// What a grid is for in a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridRole {
    /// The density (`medium.density.grid`).
    Density,
    /// Emission through the blackbody spectrum (`medium.emission.kind = "blackbody"`).
    Blackbody,
    /// Emission as a colour times the value (`medium.emission.kind = "grid_scale"`).
    EmissionColor,
    /// Not used by the scene.
    Unused,
}

impl GridRole {
    /// Every role, in the order the viewer lists them.
    pub const ALL: [GridRole; 4] = [Self::Density, Self::Blackbody, Self::EmissionColor, Self::Unused];

    /// A short name for listings.
    pub fn name(self) -> &'static str {
        match self {
            Self::Density => "density",
            Self::Blackbody => "emission by blackbody",
            Self::EmissionColor => "emission by colour",
            Self::Unused => "unused",
        }
    }
}

/// Which tool's naming the file follows, as far as its grids tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Writer {
    /// Blender's Mantaflow (the file has a `shadow` grid).
    Blender,
    /// Any other tool (Houdini, EmberGen, ...): the names alone decide.
    Other,
}

/// Why a grid got its role.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RoleReason {
    /// Named like a density (the word matched).
    DensityName(&'static str),
    /// No grid is named like a density: the first scalar grid left.
    FirstScalar,
    /// Named like a temperature (the word matched).
    TemperatureName(&'static str),
    /// Named like a flame (the word matched).
    FlameName(&'static str),
    /// Blender's flame: what its Principled Volume reads as the temperature.
    BlenderFlame(&'static str),
    /// Blender's `temperature`: Mantaflow's normalised heat, which its
    /// Principled Volume does not read (it reads the flame).
    BlenderHeat,
    /// Another grid won the same role (its name).
    Outranked(String),
    /// Blender's light cache (`shadow`), never a density.
    LightCache,
    /// Named like a velocity (`vel*`).
    Velocity,
    /// Not a scalar float grid (its tree type).
    NotScalar(String),
    /// No name matched and a density was already found.
    NoMatch,
}

impl fmt::Display for RoleReason {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Self::DensityName(w) => write!(f, "named like a density ({w:?})"),
            Self::FirstScalar => f.write_str("no grid is named like a density: the first scalar grid"),
            Self::TemperatureName(w) => write!(f, "named like a temperature ({w:?})"),
            Self::FlameName(w) => write!(f, "named like a flame ({w:?})"),
            Self::BlenderFlame(w) => {
                write!(f, "Blender's flame ({w:?}): what its Principled Volume reads as the temperature")
            }
            Self::BlenderHeat => {
                f.write_str("Blender's normalised heat: its Principled Volume reads the flame as the temperature")
            }
            Self::Outranked(by) => write!(f, "{by:?} ranks first for that role"),
            Self::LightCache => f.write_str("Blender's light cache, not a density"),
            Self::Velocity => f.write_str("a velocity"),
            Self::NotScalar(t) => write!(f, "{t}, not a scalar float grid"),
            Self::NoMatch => f.write_str("no role matches its name"),
        }
    }
}

/// One grid's guess.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridGuess {
    /// The grid's name.
    pub name: String,
    /// Its role.
    pub role: GridRole,
    /// Why.
    pub reason: RoleReason,
}

/// The emission a guess found: the grid, and whether it is a flame mask (0 to
/// about 1) or a temperature, for the mapping to kelvin.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmissionGuess {
    /// The grid's name.
    pub grid: String,
    /// True for a flame mask, false for a temperature.
    pub flame: bool,
}

/// The roles of every grid of a file, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RoleGuess {
    /// Whose naming the file follows.
    pub writer: Writer,
    /// One entry per grid, in file order.
    pub grids: Vec<GridGuess>,
    /// The emission, if a grid got it.
    pub emission: Option<EmissionGuess>,
}

impl RoleGuess {
    /// The grid guessed as the density, if any.
    pub fn density(&self) -> Option<&str> {
        self.role_of(GridRole::Density)
    }

    /// The first grid with `role`.
    pub fn role_of(&self, role: GridRole) -> Option<&str> {
        self.grids.iter().find(|g| g.role == role).map(|g| g.name.as_str())
    }

    /// One line per grid: `"name": role (reason)`.
    pub fn lines(&self) -> Vec<String> {
        self.grids.iter().map(|g| format!("{:?}: {} ({})", g.name, g.role.name(), g.reason)).collect()
    }
}

/// The word of `words` that `name` matches (see the module doc), with its rank.
fn matches(name: &str, words: &[&'static str]) -> Option<(usize, &'static str)> {
    let lower = name.to_ascii_lowercase();
    let parts: Vec<&str> = lower.split(|c: char| !c.is_ascii_alphanumeric()).collect();
    words.iter().enumerate().find(|(_, w)| lower == **w || parts.contains(w)).map(|(i, w)| (i, *w))
}

/// Whether `name` matches a word of `words` (see the module doc).
pub fn name_matches(name: &str, words: &[&'static str]) -> bool {
    matches(name, words).is_some()
}

/// The best-ranked grid among `candidates` (index, rank, word); file order breaks ties.
fn best(candidates: &[(usize, usize, &'static str)]) -> Option<(usize, &'static str)> {
    candidates.iter().min_by_key(|(i, rank, _)| (*rank, *i)).map(|(i, _, w)| (*i, *w))
}

/// The grids of `list` (by index) matching `words`, among those still unassigned.
fn candidates(list: &[Entry], open: &[bool], words: &[&'static str]) -> Vec<(usize, usize, &'static str)> {
    list.iter()
        .enumerate()
        .filter(|(i, _)| open[*i])
        .filter_map(|(i, g)| matches(g.name, words).map(|(rank, w)| (i, rank, w)))
        .collect()
}

/// A grid as the guess sees it: its name, and its tree type unless it is a
/// scalar float grid.
struct Entry<'a> {
    name: &'a str,
    not_scalar: Option<&'a str>,
}

/// Guesses the role of every grid of a file from `grids` (see the module doc).
pub fn guess_roles(grids: &[GridInfo]) -> RoleGuess {
    let entries: Vec<Entry> = grids
        .iter()
        .map(|g| Entry { name: &g.name, not_scalar: (g.kind == ValueKind::Other).then_some(g.type_name.as_str()) })
        .collect();
    guess(&entries)
}

fn guess(grids: &[Entry]) -> RoleGuess {
    let writer =
        if grids.iter().any(|g| g.name.eq_ignore_ascii_case(BLENDER_SHADOW)) { Writer::Blender } else { Writer::Other };
    let mut out: Vec<GridGuess> = grids
        .iter()
        .map(|g| GridGuess { name: g.name.to_owned(), role: GridRole::Unused, reason: RoleReason::NoMatch })
        .collect();
    // Grids that can take no role, with why.
    let mut open = vec![true; grids.len()];
    for (i, g) in grids.iter().enumerate() {
        let skip = if let Some(t) = g.not_scalar {
            Some(RoleReason::NotScalar(t.to_owned()))
        } else if g.name.eq_ignore_ascii_case(BLENDER_SHADOW) {
            Some(RoleReason::LightCache)
        } else if g.name.to_ascii_lowercase().starts_with("vel") {
            Some(RoleReason::Velocity)
        } else {
            None
        };
        if let Some(reason) = skip {
            out[i].reason = reason;
            open[i] = false;
        }
    }
    // Density first: a file named like one keeps it, whatever else matches.
    let density = candidates(grids, &open, &DENSITY_NAMES);
    if let Some((i, w)) = best(&density) {
        assign(&mut out, &mut open, i, GridRole::Density, RoleReason::DensityName(w));
        outranked(&mut out, &mut open, &density, i);
    }
    // Emission: Blender's flame, or a temperature, then a flame.
    let temperature = candidates(grids, &open, &TEMPERATURE_NAMES);
    let flame = candidates(grids, &open, &FLAME_NAMES);
    let emission = match (writer, best(&temperature), best(&flame)) {
        (Writer::Blender, _, Some((i, w))) => Some((i, RoleReason::BlenderFlame(w), true)),
        (Writer::Blender, _, None) => None,
        (Writer::Other, Some((i, w)), _) => Some((i, RoleReason::TemperatureName(w), false)),
        (Writer::Other, None, Some((i, w))) => Some((i, RoleReason::FlameName(w), true)),
        (Writer::Other, None, None) => None,
    };
    if writer == Writer::Blender {
        for (i, _, _) in &temperature {
            out[*i].reason = RoleReason::BlenderHeat;
            open[*i] = false;
        }
    }
    let emission = emission.map(|(i, reason, is_flame)| {
        assign(&mut out, &mut open, i, GridRole::Blackbody, reason);
        outranked(&mut out, &mut open, &temperature, i);
        outranked(&mut out, &mut open, &flame, i);
        EmissionGuess { grid: grids[i].name.to_owned(), flame: is_flame }
    });
    // No density named: the first scalar grid left.
    if !out.iter().any(|g| g.role == GridRole::Density)
        && let Some(i) = (0..grids.len()).find(|i| open[*i])
    {
        assign(&mut out, &mut open, i, GridRole::Density, RoleReason::FirstScalar);
    }
    RoleGuess { writer, grids: out, emission }
}

/// Gives grid `i` its role.
fn assign(out: &mut [GridGuess], open: &mut [bool], i: usize, role: GridRole, reason: RoleReason) {
    out[i].role = role;
    out[i].reason = reason;
    open[i] = false;
}

/// Marks the other still-open `candidates` as outranked by grid `winner`.
fn outranked(out: &mut [GridGuess], open: &mut [bool], candidates: &[(usize, usize, &'static str)], winner: usize) {
    let by = out[winner].name.clone();
    for (i, _, _) in candidates {
        if open[*i] {
            out[*i].reason = RoleReason::Outranked(by.clone());
            open[*i] = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scalar grid, or (`vec3`) a vector one.
    fn info(name: &str, vec3: bool) -> Entry<'_> {
        Entry { name, not_scalar: vec3.then_some("Tree_vec3s_5_4_3") }
    }

    #[test]
    fn names_match_whole_or_by_part_ignoring_case() {
        assert_eq!(matches("Density", &DENSITY_NAMES), Some((0, "density")));
        assert_eq!(matches("smoke_density", &DENSITY_NAMES), Some((0, "density")));
        assert_eq!(matches("flame.0", &FLAME_NAMES), Some((0, "flame")));
        assert_eq!(matches("densities", &DENSITY_NAMES), None, "a part must equal the word");
        assert_eq!(matches("TEMP", &TEMPERATURE_NAMES), Some((2, "temp")));
    }

    #[test]
    fn without_a_density_name_the_first_scalar_grid_left_is_the_density() {
        let g = guess(&[info("vel", false), info("heat", false), info("q", false)]);
        assert_eq!(g.density(), Some("q"));
        assert_eq!(g.grids[2].reason, RoleReason::FirstScalar);
        assert_eq!(g.grids[0].reason, RoleReason::Velocity, "a scalar vel grid is still a velocity");
        assert_eq!(g.emission, Some(EmissionGuess { grid: "heat".into(), flame: false }));
        let none = guess(&[info("velocity", true)]);
        assert_eq!((none.density(), none.emission.as_ref()), (None, None));
    }
}
