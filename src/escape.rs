//! File names and file text as messages show them, with control characters escaped: the one
//! way a message prints a name (input.rs re-exports it beside the reads).

use std::fmt::Write as _;
use std::path::Path;

/// A path as messages print it: lossy UTF-8 with control characters escaped (`\n`,
/// `\u{1b}`), so a file name cannot move the cursor or recolour the terminal.
pub fn shown(path: &Path) -> String {
    escaped(&path.to_string_lossy())
}

/// `text` from a file (a material name) with control characters escaped, as [`shown`].
pub fn escaped(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        if c.is_control() {
            let _ = write!(out, "{}", c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}
