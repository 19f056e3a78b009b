//! The status bar: frames, speed, size, whether the image is denoised, backend, UI time, latency, build time,
//! a vdb density's voxels and memory, the scene's source, and errors, warnings and notices.

use super::state::{Notice, OutputSettings};
use super::worker::{PREVIEW_DIVISOR, Snapshot};
use egui::Ui;

/// What the status bar shows.
pub struct Status<'a> {
    /// The snapshot on screen.
    pub snapshot: &'a Snapshot,
    /// Output settings (size, spp cap).
    pub output: &'a OutputSettings,
    /// Milliseconds the last UI frame took.
    pub ui_ms: f64,
    /// From the last change to its first image, milliseconds.
    pub last_latency_ms: Option<f64>,
    /// Where the scene came from.
    pub source_label: &'a str,
    /// The scene's warnings.
    pub warnings: Vec<String>,
    /// The current notice.
    pub notice: Option<&'a Notice>,
    /// What a sequence's frame cache holds, if the scene plays one.
    pub frame_cache: Option<crate::sequence::cache::CacheStats>,
}

/// Draws the status bar.
pub fn status_ui(ui: &mut Ui, s: &Status) {
    let snap = s.snapshot;
    let out = s.output;
    ui.horizontal_wrapped(|ui| {
        let res = if snap.preview {
            format!("{}x{} preview", (out.width / PREVIEW_DIVISOR).max(1), (out.height / PREVIEW_DIVISOR).max(1))
        } else {
            format!("{}x{}", out.width, out.height)
        };
        ui.label(format!("{} / {} spp", snap.frames, out.max_spp));
        ui.separator();
        ui.label(format!("{:.1} ms/frame", snap.frame_ms));
        ui.separator();
        ui.label(format!("{:.2} M samples/s", snap.samples_per_sec / 1e6));
        ui.separator();
        ui.label(res);
        ui.separator();
        if let Some(r) = &snap.reweighted {
            let a = r.from_albedo;
            let from = if a[0] == a[1] && a[1] == a[2] { format!("{:.4}", a[0]) } else { format!("{a:.4?}") };
            ui.label(format!("albedo edit: reweighted from {} spp at albedo {from}", r.frames)).on_hover_text(
                "The image at the new albedo, made at once from the earlier render's accumulation by scattering \
                 order; the render at the new albedo takes over once it has as many frames",
            );
            ui.separator();
        }
        if let Some(d) = &snap.denoised {
            let what = if d.split { "raw | denoised split" } else { "denoised" };
            let made = d.ms.map_or_else(|| "on the GPU".to_string(), |ms| format!("{ms:.0} ms"));
            ui.label(format!("{what} ({} spp, {made})", d.frames)).on_hover_text(
                "The image shown is filtered for display; the accumulation stays raw and unbiased. The \
                 denoised image is remade as often as its cost allows, from the frames it names",
            );
            ui.separator();
        }
        // Why this backend, while the image on screen is the chosen one's (a
        // fallback says why in its notice).
        let backend = match snap.backend == out.backend {
            true => format!("{}: {}", snap.backend.label(), out.backend_why),
            false => snap.backend.label().to_string(),
        };
        ui.label(backend).on_hover_text("The backend that rendered the image on screen, and why it was chosen");
        ui.separator();
        ui.label(format!("UI {:.1} ms", s.ui_ms)).on_hover_text("Time spent building this UI frame");
        if let Some(l) = s.last_latency_ms {
            ui.separator();
            ui.label(format!("change to image {l:.0} ms"))
                .on_hover_text("From the last parameter change to its first image on screen");
        }
        ui.separator();
        ui.label(format!("build {:.0} ms", snap.build_ms)).on_hover_text("Validating the scene and baking its grids");
        if let Some(c) = &s.frame_cache {
            ui.separator();
            let load = c.mean_load_ms.map_or_else(String::new, |ms| format!(", {ms:.0} ms a load"));
            ui.label(format!(
                "cache {} frames, {:.1} of {:.0} MB{load}",
                c.frames.len(),
                c.bytes as f64 / 1e6,
                c.budget_bytes as f64 / 1e6
            ))
            .on_hover_text(
                "Frames of the sequence loaded ahead of the playhead, within animation.cache_mb; the load time \
                 is the mean time to read and place one frame",
            );
        }
        if let Some(res) = grid_resolution(snap) {
            ui.separator();
            ui.label(format!("grid {} x {} x {}", res[0], res[1], res[2])).on_hover_text("Voxels of the density grid");
        }
        if let Some((text, report)) = sparse_summary(snap) {
            ui.separator();
            let l = ui.label(text);
            if let Some(r) = report {
                l.on_hover_text(r);
            }
        }
        ui.separator();
        ui.label(s.source_label);
    });
    if let Some(e) = &snap.error {
        ui.colored_label(ui.visuals().error_fg_color, e);
    }
    // The description's warnings, then the built scene's (what only building
    // finds: a volpath medium too dense to track quickly).
    // Not while the edit failed to build: the scene shown is the last good one.
    let built = match (&snap.scene, &snap.error) {
        (Some(scene), None) => scene.warnings(),
        _ => Vec::new(),
    };
    for w in s.warnings.iter().chain(&built) {
        ui.colored_label(ui.visuals().warn_fg_color, w);
    }
    if let Some(n) = s.notice
        && n.at.elapsed().as_secs() < 10
    {
        let c = if n.error { ui.visuals().error_fg_color } else { ui.visuals().text_color() };
        ui.colored_label(c, &n.text);
    }
}

/// The voxel resolution of a scene's grid file (not of a bake).
fn grid_resolution(snap: &Snapshot) -> Option<[u32; 3]> {
    let scene = snap.scene.as_ref()?;
    match (&scene.scene.medium.density, &scene.medium.density) {
        (crate::scene::DensityDesc::Grid(_), crate::density::Density::Grid(g)) => Some(g.resolution().to_array()),
        _ => None,
    }
}

/// For a vdb density: "N active voxels, B bricks, M MB" from the built scene,
/// and its density report (file, grid and why) for the tooltip.
fn sparse_summary(snap: &Snapshot) -> Option<(String, Option<String>)> {
    let scene = snap.scene.as_ref()?;
    // The file's sparse grid, also where the auto bake renders a dense copy.
    let st = scene.sparse_stats?;
    let text = format!("{} active voxels, {} bricks, {:.2} MB", st.active_voxels, st.bricks, st.bytes as f64 / 1e6);
    Some((text, scene.density_report.clone()))
}
