//! The scene description: what a TOML scene file says, with a documented default
//! for every key, following `scene-conventions.md`.
//!
//! How it works: these plain serde structs hold the file's values as written (f64,
//! unvalidated). [`load`] parses text and applies `--set` overrides;
//! [`crate::RenderScene::build`] validates everything and turns it into what the
//! renderers consume. Unknown keys are rejected everywhere.

mod animation_desc;
mod density_desc;
mod emission_desc;
mod extinction;
pub mod load;
mod render_kinds;
mod render_settings;
mod rgb;
mod smoke_desc;

pub use animation_desc::AnimationDesc;
pub use density_desc::{DensityDesc, GridDesc, NoiseDesc, TransformDesc, UpAxis, VdbDesc};
pub use emission_desc::{BlackbodyDesc, EmissionDesc, GridScaleDesc};
pub use extinction::{extinction_of, split_extinction};
pub use render_kinds::{FreeFlight, IntegratorKind, March, Quadrature, Termination, Tonemap, TransmittanceEstimator};
pub use render_settings::RenderSettings;
pub use rgb::Rgb;
pub use smoke_desc::{
    EmitterDesc, EmitterShape, SMOKE_BYTES_PER_CELL, SMOKE_MAX_CELLS, SMOKE_RES, SmokeAdvection, SmokeBoundary,
    SmokeDesc,
};

use serde::{Deserialize, Serialize};

pub use crate::rng::SamplerKind;

/// A whole scene file. Every field has a default: an empty file is the canonical
/// homogeneous sphere of the conventions.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    /// Constant radiance behind the volume (RGB); default black.
    pub background: Rgb,
    /// The background is a uniform environment that also lights the medium
    /// (default false: it is only seen through the volume).
    pub background_lights: bool,
    /// The pinhole camera.
    pub camera: CameraDesc,
    /// The volume's boundary.
    pub volume: VolumeDesc,
    /// The participating medium inside it.
    pub medium: MediumDesc,
    /// The directional light.
    pub light: LightDesc,
    /// Integrator settings.
    pub render: RenderSettings,
    /// How the linear image is shown and written to PNG (never what is rendered).
    pub display: DisplayDesc,
    /// `[denoise]`: how the shown image is denoised (never what is rendered);
    /// absent: the defaults of [`crate::denoise::DenoiseDesc`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub denoise: Option<crate::denoise::DenoiseDesc>,
    /// `[animation]`: the frames of a sequence and the one shown.
    #[serde(skip_serializing_if = "AnimationDesc::is_default")]
    pub animation: AnimationDesc,
}

/// `[display]`: exposure and tone map, applied to the linear image when it is
/// shown or written to PNG; EXR stays linear and ignores both. Changing them
/// never restarts accumulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DisplayDesc {
    /// Exposure in stops: radiance is multiplied by 2^exposure; default 0.
    pub exposure: f64,
    /// Tone map after exposure; default `"clamp"`.
    pub tonemap: Tonemap,
}

impl Default for Rgb {
    fn default() -> Self {
        Rgb::grey(0.0)
    }
}

/// `[camera]`: a pinhole camera with a vertical field of view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraDesc {
    /// Camera position (world).
    pub eye: [f64; 3],
    /// Point looked at (world).
    pub target: [f64; 3],
    /// Up hint (world); need not be orthogonal to the view direction.
    pub up: [f64; 3],
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f64,
}

impl Default for CameraDesc {
    /// The canonical camera of the conventions.
    fn default() -> Self {
        Self { eye: [0.0, 0.0, 4.0], target: [0.0; 3], up: [0.0, 1.0, 0.0], fov_y_deg: 40.0 }
    }
}

/// Which boundary the volume has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// A sphere: `center`, `radius`.
    #[default]
    Sphere,
    /// An axis-aligned box: `min`, `max`.
    Box,
}

/// The bakes a scene's build makes ([`Scene::bakes`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bakes {
    /// A density grid is baked: a noise density's `render.bake_density`, or
    /// the dense copy of an OpenVDB grid that `render.auto_bake` makes.
    pub density: bool,
    /// The optical depth toward the light is baked into a grid.
    pub light: bool,
}

/// `[volume]`: the boundary outside which space is vacuum. Keys that the chosen
/// shape does not use are refused when the scene is built.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VolumeDesc {
    /// `"sphere"` or `"box"`; absent: a sphere, or with a vdb density and no
    /// other volume key, a box around the grid's active voxels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeKind>,
    /// Sphere centre; default the origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    /// Sphere radius; default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Box minimum corner; default (-1, -1, -1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 3]>,
    /// Box maximum corner; default (1, 1, 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 3]>,
}

/// `[medium]`: coefficients per unit length, scaled at each point by the density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MediumDesc {
    /// Absorption coefficient sigma_a (scalar or RGB); default 0.5.
    pub sigma_a: Rgb,
    /// Scattering coefficient sigma_s (scalar or RGB); default 1.0.
    pub sigma_s: Rgb,
    /// Extinction sigma_t, the other way to give the medium with
    /// [`Self::albedo`] (never with sigma_a or sigma_s). Read from scene text
    /// and turned into sigma_a and sigma_s there, so `None` in every scene
    /// [`load`] returns; a scene made in code calls [`Self::set_extinction`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_t: Option<Rgb>,
    /// Albedo sigma_s / sigma_t per channel, in [0, 1]: see [`Self::sigma_t`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub albedo: Option<Rgb>,
    /// Henyey-Greenstein asymmetry, |g| < 1; default 0 (isotropic).
    pub g: f64,
    /// Density field; default the constant 1.
    pub density: DensityDesc,
    /// Emitted radiance Le (RGB, or a grid-driven table); absent means no emission.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emission: Option<EmissionDesc>,
}

impl Default for MediumDesc {
    fn default() -> Self {
        Self {
            sigma_a: Rgb::grey(0.5),
            sigma_s: Rgb::grey(1.0),
            sigma_t: None,
            albedo: None,
            g: 0.0,
            density: DensityDesc::default(),
            emission: None,
        }
    }
}

/// `[light]`: one directional light.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightDesc {
    /// Direction from any point toward the light (normalised when loaded).
    pub dir_to_light: [f64; 3],
    /// Irradiance E on a plane perpendicular to the light (RGB).
    pub irradiance: Rgb,
}

impl Default for LightDesc {
    fn default() -> Self {
        Self { dir_to_light: [1.0, 1.0, 1.0], irradiance: Rgb::grey(3.0) }
    }
}

impl Scene {
    /// The scene as far as rendering is concerned: `[display]` (exposure, tone
    /// map) and `[denoise]` only change how the image is shown, so they are
    /// reset to their defaults.
    pub fn render_part(&self) -> Scene {
        Scene { display: Default::default(), denoise: None, ..self.clone() }
    }

    /// Which bakes building this scene makes: the density bake for a noise
    /// density with `render.bake_density`, the light bake for a heterogeneous
    /// density that scatters with `render.bake_light` (an absorbing-only medium
    /// never looks toward the light). The one rule: the build follows it, and
    /// the viewer's "building and baking" mark says it before the build starts.
    pub fn bakes(&self) -> Bakes {
        let (m, r) = (&self.medium, &self.render);
        let auto = self.auto_bakes();
        Bakes {
            density: (matches!(m.density, DensityDesc::Noise(_)) && r.bake_density > 0) || auto,
            // As f32, the renderer's precision: a sigma_s below f32's range is 0 there.
            // The bake is of one time: with a shutter the light moves with the
            // medium, so it is marched instead (correct rather than fast).
            light: (r.bake_light > 0 || auto)
                && !r.has_shutter()
                && !matches!(m.density, DensityDesc::Constant(_))
                && (m.sigma_s.max_channel() as f32) > 0.0,
        }
    }

    /// Whether the build chooses bakes by itself (`render.auto_bake`): for an
    /// OpenVDB density (a file or a sequence) under the ray marcher, without
    /// motion blur (a shutter moves the sparse grid's lookups, and a bake
    /// holds one time). The density copy may still be left out where it would
    /// be too large (`render_scene::auto_bake::DENSE_MAX_CELLS`).
    pub fn auto_bakes(&self) -> bool {
        self.render.auto_bake
            && !self.render.has_shutter()
            && self.render.integrator == IntegratorKind::RayMarch
            && matches!(self.medium.density, DensityDesc::Vdb(_))
    }

    /// Things the scene asks for that the renderer cannot honour, said plainly
    /// (the CLI prints them, the viewer shows them next to the control).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.render.march == March::Backward && self.render.termination != Termination::None {
            out.push(format!(
                "render.termination = {:?} has no effect with render.march = \"backward\": \
                 backward marching starts at the far end and cannot stop early",
                self.render.termination
            ));
        }
        if matches!(
            self.medium.density,
            DensityDesc::Constant(_) | DensityDesc::Grid(_) | DensityDesc::Vdb(_) | DensityDesc::Smoke(_)
        ) && self.render.bake_density != 0
        {
            out.push("render.bake_density only applies to a noise density; ignored".into());
        }
        if matches!(self.medium.density, DensityDesc::Constant(_)) && self.render.bake_light != 0 {
            out.push(
                "render.bake_light is not needed for a homogeneous medium (closed-form \
                 transmittance); ignored"
                    .into(),
            );
        }
        if self.render.has_shutter()
            && self.render.bake_light != 0
            && !matches!(self.medium.density, DensityDesc::Constant(_))
        {
            out.push(
                "render.bake_light is not used with render.shutter > 0: the bake holds one time, so the light \
                 is marched at each sample's time"
                    .into(),
            );
        }
        if self.render.integrator == IntegratorKind::Volpath {
            let r = &self.render;
            let d = RenderSettings::default();
            for (key, set) in [
                ("render.termination", r.termination != d.termination),
                ("render.march", r.march != d.march),
                ("render.bake_light", r.bake_light != d.bake_light),
                ("render.steps", r.steps != d.steps || r.step_length.is_some()),
            ] {
                if set {
                    out.push(format!(
                        "{key} belongs to the ray marcher and has no effect with render.integrator = \"volpath\""
                    ));
                }
            }
            if matches!(self.medium.density, DensityDesc::Constant(_))
                && r.transmittance != TransmittanceEstimator::default()
            {
                out.push(
                    "render.transmittance has no effect on a homogeneous medium: its transmittance is in \
                     closed form"
                        .into(),
                );
            }
            if matches!(self.medium.density, DensityDesc::Constant(_)) && r.free_flight != FreeFlight::default() {
                out.push("render.free_flight has no effect on a homogeneous medium: it has no lookup to save".into());
            }
        }
        out
    }

    /// The scene as TOML text that [`load::parse_scene`] reads back to the same scene.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bakes_follow_the_density_and_what_scatters() {
        let mut s = Scene::default();
        (s.render.bake_density, s.render.bake_light) = (64, 32);
        // A constant density has closed-form transmittance: nothing to bake.
        assert_eq!(s.bakes(), Bakes { density: false, light: false });
        s.medium.density = DensityDesc::Noise(NoiseDesc::default());
        assert_eq!(s.bakes(), Bakes { density: true, light: true });
        // Absorption alone never looks toward the light; a sigma_s below f32's
        // range is 0 to the renderer.
        for sigma_s in [0.0, 1e-50] {
            s.medium.sigma_s = Rgb::grey(sigma_s);
            assert_eq!(s.bakes(), Bakes { density: true, light: false }, "sigma_s {sigma_s}");
        }
        s.render.bake_density = 0;
        assert_eq!(s.bakes(), Bakes { density: false, light: false });
        // An OpenVDB density under the ray marcher bakes by itself, unless told
        // not to or rendered by volpath.
        s.medium.sigma_s = Rgb::grey(1.0);
        (s.render.bake_density, s.render.bake_light) = (0, 0);
        s.medium.density = DensityDesc::Vdb(VdbDesc {
            path: "a.vdb".into(),
            grid: None,
            scale: 1.0,
            up: UpAxis::Y,
            transform: None,
            fit: false,
        });
        assert_eq!(s.bakes(), Bakes { density: true, light: true });
        s.render.integrator = IntegratorKind::Volpath;
        assert_eq!(s.bakes(), Bakes { density: false, light: false });
        s.render.integrator = IntegratorKind::RayMarch;
        s.render.auto_bake = false;
        assert_eq!(s.bakes(), Bakes { density: false, light: false });
    }
}
