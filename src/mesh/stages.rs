//! How long each stage of a mesh load took, logged at debug level (`RUST_LOG=vkshade=debug`):
//! the figures behind the loading benchmarks.

use std::path::Path;

use crate::input::shown;

/// The milliseconds each stage of a load took, for `RUST_LOG=vkshade=debug`.
pub(super) struct Stages {
    last: std::time::Instant,
    laps: Vec<(&'static str, f64)>,
}

impl Stages {
    pub(super) fn start() -> Self {
        Stages {
            last: std::time::Instant::now(),
            laps: Vec::new(),
        }
    }

    pub(super) fn lap(&mut self, stage: &'static str) {
        let now = std::time::Instant::now();
        self.laps
            .push((stage, (now - self.last).as_secs_f64() * 1e3));
        self.last = now;
    }

    pub(super) fn log(&self, path: &Path) {
        let laps: Vec<String> = self
            .laps
            .iter()
            .map(|(stage, ms)| format!("{stage} {ms:.1} ms"))
            .collect();
        log::debug!("{}: loaded: {}", shown(path), laps.join(", "));
    }
}
