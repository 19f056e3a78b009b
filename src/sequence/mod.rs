//! Frame-numbered OpenVDB sequences (`smoke_####.vdb`): which frames exist, which
//! range a scene plays, and the file of one frame.
//!
//! How it works: a density whose `path` holds a frame-number run
//! ([`pattern::FramePattern`]) is a sequence. [`Timeline::of`] lists the files the
//! pattern matches in its folder (on disk, or among the embedded assets for a
//! preset), takes `[animation]`'s `first` and `last` or, where absent, the lowest
//! and highest frame found, and keeps the frames of that range that have no
//! file, so a render of one of them names it. [`Timeline::frame_path`] gives the
//! file of the frame a scene shows (`animation.frame`, default `first`). The
//! render scene reads that file as it reads a single one
//! (`render_scene::sequence`); the viewer loads frames ahead of its playhead
//! into a [`cache::FrameCache`].

pub mod cache;
pub mod pattern;
pub mod write;

use crate::assets::AssetSource;
use crate::error::SceneError;
use crate::scene::{AnimationDesc, DensityDesc, Scene};
use pattern::FramePattern;

/// The last frame of a simulation without `animation.last`: ten seconds at 24 fps.
pub const SIMULATION_LAST: i64 = 240;

/// The frames of a sequence a scene plays.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// The file pattern; `None` for a simulation (its frames are solver steps).
    pub pattern: Option<FramePattern>,
    /// First frame played.
    pub first: i64,
    /// Last frame played.
    pub last: i64,
    /// Frames per second.
    pub fps: f64,
    /// Playback wraps from `last` to `first`.
    pub looping: bool,
    /// Frames in `first..=last` with no file, ascending.
    pub missing: Vec<i64>,
    /// Frames on disk, ascending (also those outside the range).
    pub on_disk: Vec<i64>,
}

impl Timeline {
    /// The sequence `scene` plays, `None` when its density is not a sequence.
    /// Errors: a pattern that matches no file, a folder that cannot be read, a
    /// malformed pattern or `[animation]` value, each naming its key.
    pub fn of(scene: &Scene, assets: &AssetSource) -> Result<Option<Self>, SceneError> {
        if let DensityDesc::Smoke(_) = &scene.medium.density {
            return Self::simulation(&scene.animation).map(Some);
        }
        let DensityDesc::Vdb(v) = &scene.medium.density else { return Ok(None) };
        let pattern = FramePattern::parse(&v.path)
            .map_err(|e| SceneError::invalid("medium.density.path", &v.path, e.to_string()))?;
        let Some(pattern) = pattern else { return Ok(None) };
        Self::from_pattern(pattern, &scene.animation, assets).map(Some)
    }

    /// The timeline of `pattern` under `animation`'s keys.
    pub fn from_pattern(
        pattern: FramePattern,
        animation: &AnimationDesc,
        assets: &AssetSource,
    ) -> Result<Self, SceneError> {
        animation.check()?;
        let names = crate::assets::list_folder(assets, pattern.folder()).map_err(|why| {
            SceneError::invalid("medium.density.path", &pattern.written, format!("its folder cannot be listed: {why}"))
        })?;
        let mut on_disk: Vec<i64> = names.iter().filter_map(|n| pattern.frame_of(n)).collect();
        on_disk.sort_unstable();
        on_disk.dedup();
        let (Some(&lo), Some(&hi)) = (on_disk.first(), on_disk.last()) else {
            return Err(SceneError::invalid(
                "medium.density.path",
                &pattern.written,
                format!(
                    "no file matches the frame pattern in {:?} (e.g. {:?} for frame 1)",
                    crate::assets::folder_shown(assets, pattern.folder()),
                    pattern.path_for(1)
                ),
            ));
        };
        let first = animation.first.unwrap_or(lo);
        let last = animation.last.unwrap_or(hi);
        if first > last {
            let key = if animation.first.is_some() { "animation.first" } else { "animation.last" };
            return Err(SceneError::invalid(
                key,
                (first, last),
                format!("the range is empty; the files hold frames {lo} to {hi}"),
            ));
        }
        // The missing frames of a range far wider than the files would be a long
        // list: the range is bounded by the pattern's frame limit, and only the
        // frames inside it are kept.
        let missing = missing_in(&on_disk, first, last);
        Ok(Self {
            pattern: Some(pattern),
            first,
            last,
            fps: animation.fps,
            looping: animation.looping,
            missing,
            on_disk,
        })
    }

    /// The frames of a simulation: frame n is the solver's state after n steps,
    /// from `animation.first` (default 1) to `animation.last` (default
    /// [`SIMULATION_LAST`]).
    pub fn simulation(animation: &AnimationDesc) -> Result<Self, SceneError> {
        animation.check()?;
        let first = animation.first.unwrap_or(1);
        let last = animation.last.unwrap_or(SIMULATION_LAST.max(first));
        if first < 0 {
            return Err(SceneError::invalid("animation.first", first, "a simulation's frames are steps: >= 0"));
        }
        if first > last {
            return Err(SceneError::invalid("animation.last", last, format!("is before animation.first = {first}")));
        }
        let (fps, looping) = (animation.fps, animation.looping);
        Ok(Self { pattern: None, first, last, fps, looping, missing: Vec::new(), on_disk: Vec::new() })
    }

    /// What plays, for messages: the file pattern, or "the simulation".
    pub fn label(&self) -> String {
        self.pattern.as_ref().map_or_else(|| "the simulation".to_owned(), ToString::to_string)
    }

    /// The file pattern, or an error for a simulation.
    pub fn files(&self) -> Result<&FramePattern, SceneError> {
        self.pattern
            .as_ref()
            .ok_or_else(|| SceneError::invalid("medium.density", "smoke", "a simulation's frames are not files"))
    }

    /// Frames in the range.
    pub fn len(&self) -> u64 {
        (self.last - self.first) as u64 + 1
    }

    /// Always false: a timeline has at least one frame.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The frame `animation.frame` names (default `first`), refused outside the range.
    pub fn frame_of(&self, animation: &AnimationDesc) -> Result<i64, SceneError> {
        let frame = animation.frame.unwrap_or(self.first);
        if !(self.first..=self.last).contains(&frame) {
            return Err(SceneError::invalid(
                "animation.frame",
                frame,
                format!("is outside the sequence's frames {} to {}", self.first, self.last),
            ));
        }
        Ok(frame)
    }

    /// The file of `frame`, as the scene would write it; an error naming the file
    /// when it is one of the missing frames.
    pub fn frame_path(&self, frame: i64) -> Result<String, SceneError> {
        let pattern = self.files()?;
        let path = pattern.path_for(frame);
        if self.missing.binary_search(&frame).is_ok() {
            return Err(SceneError::invalid(
                "animation.frame",
                frame,
                format!("frame {frame} of {pattern} has no file {path:?}{}", self.describe_missing()),
            ));
        }
        Ok(path)
    }

    /// "; missing: 4, 7 to 9" (empty when no frame is missing).
    pub fn describe_missing(&self) -> String {
        if self.missing.is_empty() {
            return String::new();
        }
        format!("; frames without a file: {}", runs(&self.missing))
    }

    /// The frame after `frame` in playback (wrapping or holding at the end).
    pub fn next(&self, frame: i64) -> i64 {
        match frame {
            f if f >= self.last => {
                if self.looping {
                    self.first
                } else {
                    self.last
                }
            }
            f if f < self.first => self.first,
            f => f + 1,
        }
    }

    /// Seconds from `first` to `frame` at `fps`.
    pub fn time_secs(&self, frame: i64) -> f64 {
        (frame - self.first) as f64 / self.fps
    }
}

/// Frames of `first..=last` not in `on_disk` (ascending).
fn missing_in(on_disk: &[i64], first: i64, last: i64) -> Vec<i64> {
    (first..=last).filter(|f| on_disk.binary_search(f).is_err()).collect()
}

/// "4, 7 to 9, 12": ascending frames written as runs.
pub fn runs(frames: &[i64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        out.push(if j == i { frames[i].to_string() } else { format!("{} to {}", frames[i], frames[j]) });
        i = j + 1;
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder holding empty files of these names.
    fn folder_with(names: &[&str]) -> std::path::PathBuf {
        static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("volscope-seq-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in names {
            std::fs::write(dir.join(name), b"").unwrap();
        }
        dir
    }

    fn scene(path: &str, animation: AnimationDesc) -> Scene {
        let mut s = Scene::default();
        s.medium.density = DensityDesc::Vdb(crate::scene::VdbDesc {
            path: path.into(),
            grid: None,
            scale: 1.0,
            transform: None,
            up: Default::default(),
            fit: false,
        });
        s.animation = animation;
        s
    }

    #[test]
    fn finds_the_range_and_the_gaps_from_the_files() {
        let dir =
            folder_with(&["s_0001.vdb", "s_0002.vdb", "s_0005.vdb", "s_0006.vdb", "s_0006.vdb.tmp", "t_0003.vdb"]);
        let assets = AssetSource::Dir(dir.clone());
        let t = Timeline::of(&scene("s_####.vdb", AnimationDesc::default()), &assets).unwrap().unwrap();
        assert_eq!((t.first, t.last, t.missing.clone()), (1, 6, vec![3, 4]));
        assert_eq!(t.frame_path(5).unwrap(), "s_0005.vdb");
        let e = t.frame_path(3).unwrap_err().to_string();
        assert!(e.contains("s_0003.vdb") && e.contains("3 to 4"), "{e}");
        // %04d names the same files.
        let t2 = Timeline::of(&scene("s_%04d.vdb", AnimationDesc::default()), &assets).unwrap().unwrap();
        assert_eq!(t2.on_disk, t.on_disk);
        // The keys narrow the range; frame defaults to first.
        let a = AnimationDesc { first: Some(5), last: Some(6), ..AnimationDesc::default() };
        let t3 = Timeline::of(&scene("s_####.vdb", a.clone()), &assets).unwrap().unwrap();
        assert_eq!((t3.first, t3.last, t3.missing.len(), t3.frame_of(&a).unwrap()), (5, 6, 0, 5));
        let outside = AnimationDesc { frame: Some(9), ..a };
        assert!(t3.frame_of(&outside).unwrap_err().to_string().contains("animation.frame"));
    }

    #[test]
    fn a_pattern_without_files_is_refused_naming_the_key() {
        let dir = folder_with(&["other.vdb"]);
        let assets = AssetSource::Dir(dir.clone());
        let e = Timeline::of(&scene("s_####.vdb", AnimationDesc::default()), &assets).unwrap_err().to_string();
        assert!(e.contains("medium.density.path") && e.contains("no file matches"), "{e}");
        let e = Timeline::of(&scene("nowhere/s_####.vdb", AnimationDesc::default()), &assets).unwrap_err();
        assert!(e.to_string().contains("cannot be listed"), "{e}");
        let e = Timeline::of(&scene("s_##_##.vdb", AnimationDesc::default()), &assets).unwrap_err();
        assert!(e.to_string().contains("medium.density.path"), "{e}");
    }

    #[test]
    fn a_single_file_is_no_timeline() {
        let assets = AssetSource::Embedded;
        assert_eq!(Timeline::of(&scene("plume.vdb", AnimationDesc::default()), &assets).unwrap(), None);
        assert_eq!(Timeline::of(&Scene::default(), &assets).unwrap(), None);
    }

    #[test]
    fn playback_wraps_or_holds() {
        let dir = folder_with(&["s_1.vdb", "s_2.vdb", "s_3.vdb"]);
        let assets = AssetSource::Dir(dir.clone());
        let mut t = Timeline::of(&scene("s_#.vdb", AnimationDesc::default()), &assets).unwrap().unwrap();
        assert_eq!((t.next(1), t.next(3)), (2, 1));
        t.looping = false;
        assert_eq!(t.next(3), 3);
        assert_eq!(t.time_secs(3), 2.0 / 24.0);
        assert_eq!(runs(&[1, 3, 4, 5, 9]), "1, 3 to 5, 9");
    }
}
