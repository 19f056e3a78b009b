//! Saving what the viewer shows: a PNG of the display image, an EXR of the linear
//! radiance and the scene TOML of the exact parameters, side by side under one
//! timestamped name that never overwrites anything. When the image shown is
//! denoised, the PNG is the denoised image and a second EXR (`NAME.denoised.exr`)
//! holds it beside the raw one (`NAME.exr`, the accumulator's unbiased mean).
//!
//! How it works: the name is `volscope-YYYYMMDD-HHMMSS` (UTC) plus `-N` when that
//! name is taken; all three files are written atomically without overwrite (see
//! [`crate::output::write_atomically`]), so a name taken between the check and the
//! write fails cleanly and the next N is tried. The folder is made when missing.
//! The TOML's header records how the image was made (its samples per pixel, the
//! seed and the backend, [`Capture`]) and the command that renders it again.

use crate::backend::Backend;
use crate::display::DisplaySettings;
use crate::error::OutputError;
use crate::output::{Format, RgbImage, encode, write_atomically};
use crate::scene::{DensityDesc, Scene};
use std::path::{Path, PathBuf};

/// `YYYYMMDD-HHMMSS` in UTC for seconds since the Unix epoch.
pub fn utc_stamp(unix_secs: u64) -> String {
    let days = (unix_secs / 86_400) as i64;
    let secs = unix_secs % 86_400;
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}{m:02}{d:02}-{:02}{:02}{:02}", secs / 3600, secs / 60 % 60, secs % 60)
}

/// The three files of one screenshot.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    /// Display image.
    pub png: PathBuf,
    /// Linear radiance: the raw mean.
    pub exr: PathBuf,
    /// The denoised linear radiance, when the image shown was denoised.
    pub denoised_exr: Option<PathBuf>,
    /// Scene parameters.
    pub toml: PathBuf,
}

/// The scene as saved beside a screenshot: a grid path made absolute so the file
/// renders from anywhere (an embedded grid is written out beside it once).
pub(crate) fn portable_scene(scene: &Scene, assets: &crate::AssetSource, dir: &Path) -> Result<Scene, OutputError> {
    let mut s = scene.clone();
    if let DensityDesc::Grid(g) = &mut s.medium.density {
        match assets {
            crate::AssetSource::Dir(base) => {
                let p = base.join(&g.path);
                g.path = std::fs::canonicalize(&p).unwrap_or(p).display().to_string();
            }
            crate::AssetSource::Embedded => {
                let name = Path::new(&g.path).file_name().map(|n| n.to_owned()).unwrap_or_default();
                let out = dir.join(&name);
                if !out.exists() {
                    let grid = crate::assets::load_grid(assets, &g.path)
                        .map_err(|e| OutputError::Encode { path: out.clone(), message: e.to_string() })?;
                    crate::density::vol_file::write_vol(&out, &grid, false)?;
                }
                g.path = name.to_string_lossy().into_owned();
            }
        }
    }
    Ok(s)
}

/// How the image of a screenshot was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capture {
    /// Samples per pixel accumulated in it.
    pub spp: u32,
    /// The renderer that accumulated it.
    pub backend: Backend,
}

/// The header of a screenshot's TOML: how the image was made, and the command
/// that renders it again (`render.seed` is in the scene itself).
pub fn capture_header(capture: Capture, seed: u32, width: u32, height: u32) -> String {
    let Capture { spp, backend } = capture;
    format!(
        "# Saved by the volscope viewer: {spp} spp, seed {seed}, backend {backend}, {width}x{height}.\n\
         # Re-render with:\n\
         #   volscope render THIS.toml --width {width} --height {height} --spp {spp} --seed {seed} \
         --backend {backend} --out image.exr\n"
    )
}

/// Saves a screenshot in `dir` (made when missing) of `image` (the raw mean)
/// and, when shown denoised, of `denoised`, made as `capture` says;
/// `now_unix_secs` names it.
#[allow(clippy::too_many_arguments)]
pub fn save_screenshot(
    dir: &Path,
    image: &RgbImage,
    denoised: Option<&RgbImage>,
    capture: Capture,
    scene: &Scene,
    assets: &crate::AssetSource,
    display: &DisplaySettings,
    now_unix_secs: u64,
) -> Result<Saved, OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io { path: dir.to_owned(), source })?;
    let stamp = utc_stamp(now_unix_secs);
    let shown = denoised.unwrap_or(image);
    let png_bytes = encode(shown, Format::Png, display.exposure_stops, display.tonemap, Path::new("screenshot.png"))?;
    let exr_bytes = encode(image, Format::Exr, 0.0, display.tonemap, Path::new("screenshot.exr"))?;
    let denoised_bytes = match denoised {
        Some(d) => Some(encode(d, Format::Exr, 0.0, display.tonemap, Path::new("screenshot.denoised.exr"))?),
        None => None,
    };
    let toml = portable_scene(scene, assets, dir)?
        .to_toml()
        .map_err(|e| OutputError::Encode { path: dir.join("scene.toml"), message: e.to_string() })?;
    let header = capture_header(capture, scene.render.seed, image.width, image.height);
    for n in 0..10_000u32 {
        let base = if n == 0 { format!("volscope-{stamp}") } else { format!("volscope-{stamp}-{n}") };
        let saved = Saved {
            png: dir.join(format!("{base}.png")),
            exr: dir.join(format!("{base}.exr")),
            denoised_exr: denoised_bytes.as_ref().map(|_| dir.join(format!("{base}.denoised.exr"))),
            toml: dir.join(format!("{base}.toml")),
        };
        let denoised_taken = saved.denoised_exr.as_ref().is_some_and(|p| p.exists());
        if saved.png.exists() || saved.exr.exists() || saved.toml.exists() || denoised_taken {
            continue;
        }
        match write_atomically(&saved.png, &png_bytes, false) {
            Err(OutputError::Exists(_)) => continue,
            other => other?,
        }
        write_atomically(&saved.exr, &exr_bytes, false)?;
        if let (Some(path), Some(bytes)) = (&saved.denoised_exr, &denoised_bytes) {
            write_atomically(path, bytes, false)?;
        }
        write_atomically(&saved.toml, format!("{header}{toml}").as_bytes(), false)?;
        return Ok(saved);
    }
    Err(OutputError::Exists(dir.join(format!("volscope-{stamp}"))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_are_utc_calendar_dates() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-12 14:22:08 UTC.
        assert_eq!(utc_stamp(1_797_085_328), "20261212-142208");
        // A leap day.
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }

    #[test]
    fn the_header_records_spp_seed_and_backend_in_a_command_that_parses() {
        let h = capture_header(Capture { spp: 37, backend: Backend::Gpu }, 9, 64, 48);
        assert!(h.starts_with("# Saved by the volscope viewer: 37 spp, seed 9, backend gpu, 64x48."), "{h}");
        assert!(h.contains("--spp 37 --seed 9 --backend gpu"), "{h}");
        assert!(h.lines().all(|l| l.starts_with('#')), "a TOML comment, line by line: {h}");
    }
}
