//! The Markdown of `--figures`: each lesson's list of its figures and the
//! index of every lesson's list.
//!
//! How it works: [`lesson_markdown`] writes a table of the planned files with
//! their captions, then a section per file: the image itself for a PNG or SVG,
//! the `volscope render` command that makes a rendered image again, and its
//! scene TOML (once; a later file of the same scene points to the first).
//! [`index_markdown`] links every lesson's list. [`cell`] keeps a caption from
//! breaking a table cell or an image description.

use super::plan::{Plan, Planned};
use super::{FigureOptions, PLOT_SIZE, markdown_file};
use crate::lessons::Lesson;

/// Text for a Markdown table cell or image description.
fn cell(s: &str) -> String {
    s.replace('|', r"\|").replace('\n', " ").replace('[', "(").replace(']', ")")
}

/// The list of a lesson's figures: a table, then a section per file.
pub(super) fn lesson_markdown(lesson: &Lesson, options: &FigureOptions, outputs: &[&Planned]) -> String {
    let n = lesson.number;
    let mut m = format!("# Lesson {n}: {}\n\n", lesson.title);
    m.push_str(&format!(
        "Written by `volscope lesson {n} --figures DIR --size {s} --frames {f}`: images rendered on the CPU at \
         {s} x {s} pixels, {f} frames each; plots {pw} x {ph} px as PNG and as SVG. Each image's section gives the \
         `volscope render` command and the full scene TOML that make it again (the command also resolves the \
         preset's embedded grids; a saved TOML file resolves grid paths against its own folder).\n\n",
        s = options.size_px,
        f = options.frames,
        pw = PLOT_SIZE.0,
        ph = PLOT_SIZE.1,
    ));
    m.push_str("| file | caption |\n|---|---|\n");
    for o in outputs {
        m.push_str(&format!("| [{f}]({f}) | {} |\n", cell(&o.figure.caption), f = o.figure.file));
    }
    let mut shown: Vec<(&str, &str)> = Vec::new();
    for o in outputs {
        let f = &o.figure.file;
        m.push_str(&format!("\n## {f}\n\n{}\n\n", o.figure.caption));
        if f.ends_with(".png") || f.ends_with(".svg") {
            m.push_str(&format!("![{}]({f})\n\n", cell(&o.figure.caption)));
        }
        if let Some(c) = &o.command {
            m.push_str(&format!("Reproduce:\n\n```sh\n{c}\n```\n\n"));
        }
        if let Some(t) = &o.figure.scene_toml {
            match shown.iter().find(|(_, s)| *s == t.as_str()) {
                Some((first, _)) => m.push_str(&format!("Scene: the same as `{first}`'s above.\n")),
                None => {
                    m.push_str(&format!("Scene:\n\n```toml\n{}\n```\n", t.trim_end()));
                    shown.push((f, t));
                }
            }
        }
    }
    m
}

/// The index of every lesson's list.
pub(super) fn index_markdown(plans: &[Plan], options: &FigureOptions) -> String {
    let mut m = String::from("# Lesson figures\n\n");
    m.push_str(&format!(
        "Written by `volscope lesson --figures DIR --size {s} --frames {f}`: every lesson's figures ({s} x {s} px, \
         {f} frames on the CPU), each lesson with a list of its files, captions and scenes.\n\n",
        s = options.size_px,
        f = options.frames
    ));
    for p in plans {
        let md = markdown_file(p.lesson.number);
        m.push_str(&format!(
            "- [Lesson {}: {}]({md}): {} files\n",
            p.lesson.number,
            cell(p.lesson.title),
            p.outputs.len().saturating_sub(1)
        ));
    }
    m
}
