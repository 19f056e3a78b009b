//! A frame-numbered file name: `smoke_####.vdb` (a run of `#`, the frame number
//! zero-padded to the run's width) or `smoke_%04d.vdb` (printf's form, as Blender
//! writes it; `%d` pads nothing).
//!
//! How it works: [`FramePattern::parse`] splits the name into the text before the
//! frame number, the width, and the text after. It looks only at the file name,
//! not at the folders above it, so a folder called `take#2` is not a pattern.
//! [`FramePattern::path_for`] writes a frame's path and [`FramePattern::frame_of`]
//! reads a frame number back from a file name, accepting a number wider than the
//! padding (frame 10000 of `####`), as Blender and Houdini write them.

use std::fmt;

/// The largest frame number a pattern reads (Blender's own limit is 1,048,574;
/// a bound keeps the arithmetic on frames far from overflow).
pub const MAX_FRAME: i64 = 9_999_999;

/// A path whose file name holds a frame number.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FramePattern {
    /// Everything before the number (folders included).
    pub prefix: String,
    /// Digits the number is zero-padded to (1 pads nothing).
    pub width: usize,
    /// Everything after the number.
    pub suffix: String,
    /// The pattern as written, for messages.
    pub written: String,
}

/// A file name that names frames in a way volscope does not read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PatternError {
    /// Two frame-number runs in one file name.
    #[error("{0:?} has more than one frame-number run (#### or %04d); give exactly one")]
    TwoRuns(String),
    /// A `%` form other than `%d` or `%0Nd`.
    #[error("{0:?}: only %d and %0Nd (e.g. %04d) stand for the frame number")]
    BadPercent(String),
}

impl FramePattern {
    /// The pattern in `path`, `None` if its file name names no frame (a single file).
    pub fn parse(path: &str) -> Result<Option<Self>, PatternError> {
        let name_at = path.rfind(['/', '\\']).map_or(0, |i| i + 1);
        let name = &path[name_at..];
        let mut found: Option<(usize, usize, usize)> = None; // (start, end, width) within name
        let bytes = name.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let run = match bytes[i] {
                b'#' => {
                    let end = i + bytes[i..].iter().take_while(|&&b| b == b'#').count();
                    Some((i, end, end - i))
                }
                b'%' => Some(percent_run(name, i).ok_or_else(|| PatternError::BadPercent(path.to_owned()))?),
                _ => None,
            };
            match run {
                Some(r) => {
                    if found.is_some() {
                        return Err(PatternError::TwoRuns(path.to_owned()));
                    }
                    found = Some(r);
                    i = r.1;
                }
                None => i += 1,
            }
        }
        Ok(found.map(|(start, end, width)| Self {
            prefix: path[..name_at + start].to_owned(),
            width: width.max(1),
            suffix: name[end..].to_owned(),
            written: path.to_owned(),
        }))
    }

    /// The path of `frame` (negative frames get a leading minus, as printf writes them).
    pub fn path_for(&self, frame: i64) -> String {
        format!("{}{:0width$}{}", self.prefix, frame, self.suffix, width = self.width)
    }

    /// The folder part of the pattern ("" for the current folder).
    pub fn folder(&self) -> &str {
        self.prefix.rfind(['/', '\\']).map_or("", |i| &self.prefix[..i])
    }

    /// The frame `file_name` (a bare name in [`Self::folder`]) holds, if it matches:
    /// the name's part before and after the number as the pattern's, and at least
    /// `width` digits (more digits are a larger frame, never a different padding).
    pub fn frame_of(&self, file_name: &str) -> Option<i64> {
        let name_prefix = self.prefix.rfind(['/', '\\']).map_or(self.prefix.as_str(), |i| &self.prefix[i + 1..]);
        let digits = file_name.strip_prefix(name_prefix)?.strip_suffix(self.suffix.as_str())?;
        let unsigned = digits.strip_prefix('-').unwrap_or(digits);
        // printf's width counts the sign: frame -1 of %04d is `-001`.
        if digits.len() < self.width || unsigned.is_empty() || !unsigned.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        // A number padded beyond the width (`00012` for `###`) is another pattern's file.
        if digits.len() > self.width && unsigned.len() > 1 && unsigned.starts_with('0') {
            return None;
        }
        let frame: i64 = digits.parse().ok()?;
        (frame.abs() <= MAX_FRAME).then_some(frame)
    }
}

impl fmt::Display for FramePattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.written)
    }
}

/// `%d` or `%0Nd` at byte `i` of `name`: (start, end, width).
fn percent_run(name: &str, i: usize) -> Option<(usize, usize, usize)> {
    let rest = &name[i + 1..];
    if rest.starts_with('d') {
        return Some((i, i + 2, 1));
    }
    let digits: String = rest.strip_prefix('0')?.chars().take_while(char::is_ascii_digit).collect();
    let width: usize = digits.parse().ok()?;
    let after = 1 + 1 + digits.len();
    // Widths beyond 10 digits cannot hold a frame number volscope reads.
    (rest[after - 1..].starts_with('d') && (1..=10).contains(&width)).then_some((i, i + after + 1, width))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> FramePattern {
        FramePattern::parse(s).unwrap().unwrap()
    }

    #[test]
    fn hashes_and_percent_forms_name_the_same_files() {
        let a = p("cache/smoke_####.vdb");
        let b = p("cache/smoke_%04d.vdb");
        assert_eq!((a.prefix.as_str(), a.width, a.suffix.as_str()), ("cache/smoke_", 4, ".vdb"));
        assert_eq!((b.prefix.as_str(), b.width, b.suffix.as_str()), ("cache/smoke_", 4, ".vdb"));
        assert_eq!(a.path_for(7), "cache/smoke_0007.vdb");
        assert_eq!(b.path_for(12345), "cache/smoke_12345.vdb");
        assert_eq!(p("f_%d.vdb").path_for(3), "f_3.vdb");
        assert_eq!(a.folder(), "cache");
        assert_eq!(p("x#.vdb").folder(), "");
    }

    #[test]
    fn reads_frame_numbers_back_and_rejects_other_files() {
        let a = p("dir/fluid_data_####.vdb");
        assert_eq!(a.frame_of("fluid_data_0012.vdb"), Some(12));
        assert_eq!(a.frame_of("fluid_data_12345.vdb"), Some(12345));
        assert_eq!(a.frame_of("fluid_data_012.vdb"), None, "narrower than the padding");
        assert_eq!(a.frame_of("fluid_data_00012.vdb"), None, "padded wider: another pattern's file");
        assert_eq!(a.frame_of("fluid_data_0012.vdb.tmp"), None);
        assert_eq!(a.frame_of("fluid_data_00a2.vdb"), None);
        assert_eq!(a.frame_of("fluid_data_-001.vdb"), Some(-1));
        assert_eq!(a.frame_of("other_0012.vdb"), None);
    }

    #[test]
    fn a_single_file_or_a_folder_with_hashes_is_no_pattern() {
        assert_eq!(FramePattern::parse("plume.vdb").unwrap(), None);
        assert_eq!(FramePattern::parse("take#2/plume.vdb").unwrap(), None);
        assert_eq!(FramePattern::parse("100%/plume.vdb").unwrap(), None);
    }

    #[test]
    fn refuses_two_runs_and_other_percent_forms() {
        assert!(matches!(FramePattern::parse("a_##_##.vdb"), Err(PatternError::TwoRuns(_))));
        assert!(matches!(FramePattern::parse("a_%04d_##.vdb"), Err(PatternError::TwoRuns(_))));
        assert!(matches!(FramePattern::parse("a_%s.vdb"), Err(PatternError::BadPercent(_))));
        assert!(matches!(FramePattern::parse("a_%4d.vdb"), Err(PatternError::BadPercent(_))));
        assert!(matches!(FramePattern::parse("a_%099d.vdb"), Err(PatternError::BadPercent(_))));
        let msg = FramePattern::parse("a_%s.vdb").unwrap_err().to_string();
        assert!(msg.contains("%04d"), "{msg}");
    }
}
