//! The benchmark harness: error against run time for every shading mode, measured side by side
//! on one device. A user of the renderer library (`vkshade`), as `render` is; the `bench`
//! binary is its command line.
//!
//! Sweeps geometry (an analytic sphere and torus at many tessellations, and real meshes) × light
//! count × resolution; for each case it times the floor (geometry only) and every mode in one
//! renderer, and compares each mode's float image with the f64 truth. Writes a CSV, a Markdown
//! table, error-against-time plots and error heat maps; `--report` also writes BENCHMARKS.md.
//!
//! Modules, each using only those above it in this list (`tests/modules.rs` holds them to it):
//! - plain pieces: `project` (where the repository's files are), `console` (results and
//!   progress lines), `machine` (where a result was measured), `timing` (medians, spreads,
//!   confidence intervals), `plot` (log–log plots), `splice` (BENCHMARKS.md's sections);
//! - `case` (a case's scene, one timed and compared run of it), `stability` (the stiff cases
//!   and STABILITY.md), `steady` (`--scene`), `batch_cost` (`--batch-cost`);
//! - `sweep` (which cases, and their checks), `figures` and `tables` (the sweep's plots, CSV
//!   and Markdown), `specialization` (`--specialization`, and the sweep's unit of it),
//!   `adaptive` (`--adaptive`);
//! - `shard` (the sweep's units, a share run, its record), `report` (BENCHMARKS.md), `merge`
//!   (records to outputs; the one-process sweep is one shard merged);
//! - `cli` (the flags, and the run they ask for).

mod adaptive;
mod batch_cost;
pub mod case;
pub mod cli;
mod console;
mod figures;
mod machine;
mod merge;
mod plot;
mod project;
mod report;
mod shard;
mod specialization;
mod splice;
pub mod stability;
mod steady;
mod sweep;
mod tables;
pub mod timing;
