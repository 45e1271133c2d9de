//! What `bench` prints: results on standard output (a failure to write them is an error), and
//! progress lines on standard error for logs, where the progress bar is hidden.

use anyhow::{Context as _, Result};

/// Results on standard output; a failure to write them (a closed pipe, a full device) is an
/// error, not a panic as `println!`'s.
pub fn out(text: &str) -> Result<()> {
    use std::io::Write as _;
    writeln!(std::io::stdout(), "{text}").context("cannot write to standard output")
}

/// A progress line for logs, where the progress bar is hidden (not a terminal).
pub fn note(line: &str) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        eprintln!("{line}");
    }
}
