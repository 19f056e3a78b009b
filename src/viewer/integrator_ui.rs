//! The Integrator panel: which integrator renders (the ray marcher or volpath),
//! then the controls of that one only, then what both share (the sampler, pixel
//! jitter, the seed, the density bake, and the shutter and velocity unit of a
//! file with a velocity grid).
//!
//! How it works: the integrator combo edits `render.integrator`; the panel then
//! draws [`ray_march_ui`] or [`volpath_ui`], so a control that the chosen
//! integrator ignores is not shown (its value stays in the scene, and comes back
//! when the other integrator is chosen again). Ranges come from
//! [`crate::limits::panel`]. The widgets the integrator files share are in
//! [`super::widgets`]; the sampler combo is [`sampler_ui`], drawn for both
//! integrators.

use super::highlight::mark;
use super::ray_march_ui::ray_march_ui;
use super::sampler_ui::sampler_ui;
use super::volpath_ui::volpath_ui;
use super::widgets::{bake_ui, choice_ui};
use crate::scene::{DensityDesc, IntegratorKind, Scene};
use crate::vdb::GridInfo;
use egui::{DragValue, Ui};

/// Integrator settings; `loaded` is the scene as loaded (around whose values
/// the logarithmic rails that depend on the scene are fitted), `vdb_grids` the
/// grids of a vdb density's file (a velocity grid there brings the shutter).
pub fn integrator_ui(ui: &mut Ui, scene: &mut Scene, loaded: &Scene, vdb_grids: &[GridInfo]) {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let integrator = choice_ui(
        ui,
        "integrator",
        &mut scene.render.integrator,
        &[
            (
                IntegratorKind::RayMarch,
                "ray march",
                "The lesson's marcher: fixed steps along the camera ray, single scattering toward the light. \
                 Little noise and cheap per frame, but biased by its step and light-step counts, and it \
                 misses all light scattered more than once",
            ),
            (
                IntegratorKind::Volpath,
                "volpath",
                "Unbiased Monte Carlo path tracing: free flights by delta tracking against a majorant, \
                 next-event estimation toward the light, multiple scattering. No step bias and every \
                 bounce counted, paid for with noise that falls as 1/sqrt(frames)",
            ),
        ],
    )
    .on_hover_text("Which estimator renders the scene; each option's tooltip says what it costs and buys");
    mark(ui, "render.integrator", integrator);
    match scene.render.integrator {
        IntegratorKind::RayMarch => {
            ray_march_ui(ui, &mut scene.render, &loaded.render, heterogeneous);
            if matches!(scene.medium.density, crate::scene::DensityDesc::Vdb(_)) {
                super::ray_march_ui::auto_bake_ui(ui, &mut scene.render);
            }
        }
        IntegratorKind::Volpath => volpath_ui(ui, &mut scene.render, heterogeneous),
    }
    let r = &mut scene.render;
    let sampler = sampler_ui(ui, &mut r.sampler);
    mark(ui, "render.sampler", sampler);
    ui.horizontal(|ui| {
        let pixel_jitter = ui.checkbox(&mut r.pixel_jitter, "pixel jitter").on_hover_text(
            "Send each frame's ray through a random point of the pixel (anti-aliasing); else its centre",
        );
        mark(ui, "render.pixel_jitter", pixel_jitter);
        let l = ui.label("seed");
        ui.add(DragValue::new(&mut r.seed)).labelled_by(l.id).on_hover_text("Seed of all random numbers");
    });
    if matches!(scene.medium.density, DensityDesc::Vdb(_))
        && crate::density::velocity::velocity_grid_name(vdb_grids).is_some()
    {
        let shutter = ui.add(egui::Slider::new(&mut r.shutter, 0.0..=1.0).text("shutter")).on_hover_text(
            "Motion blur from the file's velocity grid: each sample's time spreads over this fraction of a \
             frame, centred on it, and the density moves back along the velocity (0: none). The ray \
             marcher then bakes nothing (the light is marched at each sample's time: some 25 times \
             slower); volpath blurs at less than twice its unblurred cost",
        );
        mark(ui, "render.shutter", shutter);
        let scale = super::log_slider::log_slider_ui(
            ui,
            &mut r.velocity_scale,
            "velocity scale",
            &crate::limits::panel::VELOCITY_SCALE,
            loaded.render.velocity_scale,
            "The file's velocity unit in its world units per second: 1 where it stores units per second \
             (volscope simulate, Houdini, EmberGen), 2.5 voxel sizes for a Blender (Mantaflow) cache (set \
             when one is opened; times the domain's time scale if it was changed), the frame rate where \
             it stores units per frame. It sets how far the shutter moves the density, and the probe's speed",
        );
        mark(ui, "render.velocity_scale", scale);
    }
    if matches!(scene.medium.density, DensityDesc::Noise(_)) {
        let bake = bake_ui(
            ui,
            &mut r.bake_density,
            "bake density",
            "Bake the noise into a grid of this many cells along the longest axis (off: evaluate the noise directly, much slower)",
        );
        mark(ui, "render.bake_density", bake);
    }
}
