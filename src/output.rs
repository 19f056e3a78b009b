//! Writing images and files: linear OpenEXR, display-referred PNG, and the
//! atomic write both go through.
//!
//! How it works: bytes are encoded in memory, written to a hidden temporary file
//! beside the destination, flushed to disk, then moved into place. Without
//! `overwrite` the move is a hard link, which the OS refuses atomically if the
//! destination exists, so nothing the user had is ever replaced (and no
//! check-then-write race). A failure at any point removes the temporary file and
//! leaves the destination as it was. The temporary files of writes in progress
//! are listed, so that the binary's Ctrl-C / SIGTERM handler removes them
//! ([`remove_unfinished_writes`]) instead of leaving hidden files behind. A
//! process killed outright (SIGKILL, a power cut) cannot clean up; the next
//! write to the same destination removes the temporaries that no write holds
//! a lock on ([`remove_stale_temporaries`]).
//!
//! PNG follows the conventions: radiance * 2^exposure, the tone map (default clamp),
//! the sRGB transfer curve, 8 bits, rounded to nearest ([`crate::display`]).

use crate::display::display_rgb8;
use crate::error::OutputError;
use crate::scene::Tonemap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, Ordering};

/// The temporary files of the writes in progress.
static UNFINISHED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn unfinished() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves a usable list: take it as it is.
    UNFINISHED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary files of the writes still in progress; the
/// destinations are left as they were. The binary calls this when interrupted
/// (Ctrl-C, SIGTERM), just before it exits.
pub fn remove_unfinished_writes() {
    remove_unfinished_where(|_| true);
}

/// Removes (and unlists) the listed temporaries that `pick` chooses.
fn remove_unfinished_where(pick: impl Fn(&Path) -> bool) {
    unfinished().retain(|tmp| {
        if pick(tmp) {
            let _ = std::fs::remove_file(tmp);
            false
        } else {
            true
        }
    });
}

pub use crate::rgb_image::RgbImage;

/// Output formats by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// OpenEXR, linear float radiance.
    Exr,
    /// PNG, display-referred 8-bit sRGB.
    Png,
}

impl Format {
    /// The format of a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("exr") => Ok(Self::Exr),
            Some("png") => Ok(Self::Png),
            _ => Err(OutputError::UnknownFormat(path.to_owned())),
        }
    }
}

/// Encodes `img` in `format` (exposure and tone map apply to PNG only).
pub fn encode(
    img: &RgbImage,
    format: Format,
    exposure: f32,
    tonemap: Tonemap,
    path: &Path,
) -> Result<Vec<u8>, OutputError> {
    let err = |e: image::ImageError| OutputError::Encode { path: path.to_owned(), message: e.to_string() };
    let mut out = std::io::Cursor::new(Vec::new());
    match format {
        Format::Png => return encode_png_rgb8(img.width, img.height, display_rgb8(img, exposure, tonemap), path),
        Format::Exr => {
            let floats: Vec<f32> = img.pixels.iter().flat_map(|p| p.to_array()).collect();
            let buf = image::Rgb32FImage::from_raw(img.width, img.height, floats)
                .ok_or_else(|| OutputError::Encode { path: path.to_owned(), message: "buffer size".into() })?;
            buf.write_to(&mut out, image::ImageFormat::OpenExr).map_err(err)?;
        }
    }
    Ok(out.into_inner())
}

/// Encodes 8-bit sRGB bytes (row-major, 3 a pixel) of a `width` x `height`
/// image as PNG; `path` only names the file in errors.
pub fn encode_png_rgb8(width: u32, height: u32, rgb8: Vec<u8>, path: &Path) -> Result<Vec<u8>, OutputError> {
    let err = |message: String| OutputError::Encode { path: path.to_owned(), message };
    let buf = image::RgbImage::from_raw(width, height, rgb8).ok_or_else(|| err("buffer size".into()))?;
    let mut out = std::io::Cursor::new(Vec::new());
    buf.write_to(&mut out, image::ImageFormat::Png).map_err(|e| err(e.to_string()))?;
    Ok(out.into_inner())
}

/// Encodes by the path's extension and writes atomically.
pub fn save_image(
    img: &RgbImage,
    path: &Path,
    exposure: f32,
    tonemap: Tonemap,
    overwrite: bool,
) -> Result<(), OutputError> {
    let format = Format::from_path(path)?;
    let bytes = encode(img, format, exposure, tonemap, path)?;
    write_atomically(path, &bytes, overwrite)
}

static TEMP_COUNTER: AtomicU32 = AtomicU32::new(0);

/// Creates a new temporary for `path`, taking the next name while one exists
/// (a process of the same id, in another run or container, may have left it).
fn create_temporary(path: &Path) -> std::io::Result<(PathBuf, std::fs::File)> {
    // A few hundred names taken in a row means something else is wrong:
    // report that rather than loop.
    let mut last = None;
    for _ in 0..256 {
        let tmp = temp_path_for(path);
        match std::fs::File::create_new(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no free temporary name")))
}

fn temp_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Whether `candidate` is the name of a temporary that [`temp_path_for`] makes
/// for `path` (`.NAME.PID.N.tmp`).
fn is_temporary_of(path: &Path, candidate: &str) -> bool {
    let Some(name) = path.file_name() else { return false };
    let Some(rest) =
        candidate.strip_prefix(&format!(".{}.", name.to_string_lossy())).and_then(|r| r.strip_suffix(".tmp"))
    else {
        return false;
    };
    rest.split_once('.').is_some_and(|(pid, n)| pid.parse::<u32>().is_ok() && n.parse::<u32>().is_ok())
}

/// A temporary younger than this is never removed as stale: a writer creates
/// its temporary and takes the lock on it a moment later, and this keeps that
/// moment safe with a wide margin (any clock skew of a shared folder included).
const STALE_AFTER_SECS: u64 = 60;

/// Removes the hidden temporaries that writes to `path` left behind when
/// their process was killed before it could clean up (SIGKILL, a power cut).
/// Returns how many were removed.
///
/// Every write holds an exclusive lock on its temporary until it is done
/// (`File::lock`: flock on Unix, LockFileEx on Windows), so a temporary that can
/// be locked, and is over [`STALE_AFTER_SECS`] old, has no writer: not in this
/// process, nor in another process, container or machine sharing the folder.
/// Process ids are not consulted: they are reused, and differ between namespaces.
pub fn remove_stale_temporaries(path: &Path) -> usize {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let old_enough = |meta: &std::fs::Metadata| {
        meta.modified().ok().and_then(|m| m.elapsed().ok()).is_some_and(|age| age.as_secs() >= STALE_AFTER_SECS)
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        if !is_temporary_of(path, &entry.file_name().to_string_lossy()) {
            continue;
        }
        let tmp = entry.path();
        let Ok(file) = std::fs::File::open(&tmp) else { continue };
        let unheld = file.metadata().is_ok_and(|m| m.is_file() && old_enough(&m)) && file.try_lock().is_ok();
        // Closing the file releases the lock; no writer can take the name again
        // meanwhile, since writers create their temporaries with create_new.
        drop(file);
        if unheld && std::fs::remove_file(&tmp).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Writes `bytes` to `path` through a temporary file and a rename (or, without
/// `overwrite`, a hard link that fails if `path` exists).
pub fn write_atomically(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), OutputError> {
    let io = |source| OutputError::Io { path: path.to_owned(), source };
    if !overwrite && path.exists() {
        return Err(OutputError::Exists(path.to_owned()));
    }
    remove_stale_temporaries(path);
    let (tmp, mut f) = create_temporary(path).map_err(io)?;
    unfinished().push(tmp.clone());
    let result = (|| {
        // Held until the file is closed, after the move: tells
        // remove_stale_temporaries that this write is in progress. Best effort:
        // where the file system has no locks, the write goes on (and the clean-up,
        // unable to lock either, removes nothing).
        let _ = f.lock();
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
        if overwrite {
            std::fs::rename(&tmp, path).map_err(io)
        } else {
            match std::fs::hard_link(&tmp, path) {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(OutputError::Exists(path.to_owned())),
                Err(e) => Err(io(e)),
            }
        }
    })();
    drop(f);
    // After a rename the temporary name is gone; after a link or a failure remove it.
    let _ = std::fs::remove_file(&tmp);
    unfinished().retain(|p| *p != tmp);
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn exr_round_trips_linear_values() {
        let img =
            RgbImage { width: 3, height: 2, pixels: (0..6).map(|i| Vec3::new(i as f32 * 0.1, 10.5, 1e-4)).collect() };
        let bytes = encode(&img, Format::Exr, 5.0, Tonemap::Clamp, Path::new("x.exr")).unwrap();
        let back = image::load_from_memory(&bytes).unwrap().into_rgb32f();
        for (a, b) in back.pixels().zip(&img.pixels) {
            assert_eq!(a.0, b.to_array());
        }
    }

    #[test]
    fn an_interrupt_removes_unfinished_temporaries_only() {
        let dir = std::env::temp_dir().join(format!("volscope-unfinished-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let done = dir.join("done.png");
        write_atomically(&done, b"whole", false).unwrap();
        // A write caught half way: its temporary exists and is listed.
        let tmp = temp_path_for(&dir.join("half.png"));
        std::fs::write(&tmp, b"half").unwrap();
        unfinished().push(tmp.clone());
        // Only this test's entry: other tests may be writing in this process.
        remove_unfinished_where(|p| p == tmp);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read(&done).unwrap(), b"whole");
        assert!(!unfinished().contains(&tmp));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_write_removes_only_old_temporaries_no_writer_holds() {
        let dir = std::env::temp_dir().join(format!("volscope-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("shot.png");
        let old = std::time::SystemTime::now() - std::time::Duration::from_secs(STALE_AFTER_SECS + 5);
        let make = |name: &str, age: Option<std::time::SystemTime>| {
            let p = dir.join(name);
            let f = std::fs::File::create(&p).unwrap();
            if let Some(t) = age {
                f.set_modified(t).unwrap();
            }
            (p, f)
        };
        // Counters beyond any this test process reaches, and this process's own
        // id: a killed run of the same id (as in a container) left it.
        let me = std::process::id();
        let (dead, _) = make(&format!(".shot.png.{me}.4294967295.tmp"), Some(old));
        let (held, held_file) = make(&format!(".shot.png.{me}.4294967294.tmp"), Some(old));
        held_file.lock().unwrap();
        let (fresh, _) = make(".shot.png.1.4294967293.tmp", None);
        let (other, _) = make(".other.png.1.0.tmp", Some(old));
        let (unlike, _) = make(".shot.png.1.x.tmp", Some(old));
        assert!(is_temporary_of(&out, ".shot.png.12.3.tmp"));
        assert!(!is_temporary_of(&out, ".shot.png.12.tmp"));
        assert!(!is_temporary_of(&out, "shot.png.12.3.tmp"));
        write_atomically(&out, b"image", false).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"image");
        assert!(!dead.exists(), "an old temporary no writer holds stays");
        assert!(held.exists(), "a temporary a writer holds was removed");
        assert!(fresh.exists(), "a temporary just made was removed");
        assert!(other.exists() && unlike.exists(), "another file was removed");
        drop(held_file);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_writes_never_clobber() {
        let dir = std::env::temp_dir().join(format!("volscope-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.png");
        write_atomically(&p, b"first", false).unwrap();
        assert!(matches!(write_atomically(&p, b"second", false), Err(OutputError::Exists(_))));
        assert_eq!(std::fs::read(&p).unwrap(), b"first");
        write_atomically(&p, b"third", true).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"third");
        // No temporary files are left behind.
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // A missing directory fails cleanly.
        assert!(write_atomically(&dir.join("no/such/dir.png"), b"x", false).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(matches!(Format::from_path(Path::new("a.jpg")), Err(OutputError::UnknownFormat(_))));
    }
}
