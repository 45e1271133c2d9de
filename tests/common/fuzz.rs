//! The proptest harness of `fuzz_scene.rs` and `fuzz_obj.rs`: cases per test
//! (`VKSHADE_FUZZ_CASES`), a runner without failure persistence, a temporary folder, a tally of
//! accepted and rejected inputs, and the checks both make of materials and meshes.

use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};

use vkshade::mesh::Mesh;
use vkshade::scene::Material;

// ---------------------------------------------------------------------------------------------
// Harness

/// Cases per test by default: about 15 s for each of `fuzz_scene.rs` and `fuzz_obj.rs` in the
/// debug test profile on 2 cores (per test 2 to 15 s; the OBJ test, writing files, takes about
/// 0.17 ms a case).
pub const CASES: u32 = 80_000;

/// [`CASES`] cases per test, or `VKSHADE_FUZZ_CASES` where set, divided by `share` (at least
/// one); no failure persistence.
fn config(share: u32) -> ProptestConfig {
    let cases = match std::env::var("VKSHADE_FUZZ_CASES") {
        Ok(n) => n
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("VKSHADE_FUZZ_CASES={n:?} is not a whole number")),
        Err(_) => CASES,
    };
    ProptestConfig {
        cases: (cases / share).max(1),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Run `test` on [`config`]'s number of values of `strategy`, panicking with the shrunk input
/// on failure.
pub fn run<S>(name: &str, strategy: S, test: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S: Strategy,
    S::Value: Debug,
{
    run_share(name, 1, strategy, test)
}

/// As [`run`], on a `share`-th of the cases (for inputs that cost more per case).
pub fn run_share<S>(
    name: &str,
    share: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) where
    S: Strategy,
    S::Value: Debug,
{
    let mut runner = TestRunner::new(config(share));
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{name}: {e}");
    }
}

/// A folder of its own under the system temp dir, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(test: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("vkshade-fuzz-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create temp folder");
        TempDir(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Counts of accepted and rejected inputs, printed with `--nocapture`.
#[derive(Default)]
pub struct Tally {
    ok: AtomicUsize,
    err: AtomicUsize,
}

impl Tally {
    pub fn add(&self, ok: bool) {
        let counter = if ok { &self.ok } else { &self.err };
        counter.fetch_add(1, Ordering::Relaxed);
    }

    pub fn report(&self, name: &str) {
        eprintln!(
            "{name}: {} accepted, {} rejected",
            self.ok.load(Ordering::Relaxed),
            self.err.load(Ordering::Relaxed)
        );
    }
}

/// The name scene texts are parsed under: an error must start with it.
pub const SCENE_FILE: &str = "fuzz.toml";

// ---------------------------------------------------------------------------------------------
// Checks

pub fn check_material(m: &Material) -> Result<(), TestCaseError> {
    for (name, c) in [("ka", m.ka), ("kd", m.kd), ("ks", m.ks), ("ke", m.ke)] {
        prop_assert!(
            c.is_finite() && c.min_element() >= 0.0,
            "material {name} {c} is not finite and ≥ 0"
        );
    }
    prop_assert!(m.shininess.is_finite() && m.shininess >= 0.0);
    Ok(())
}

/// Indices in range and whole triangles, one unit normal per position.
pub fn check_mesh(mesh: &Mesh, finite_positions: bool) -> Result<(), TestCaseError> {
    prop_assert_eq!(mesh.indices.len() % 3, 0);
    prop_assert_eq!(mesh.normals.len(), mesh.positions.len());
    let n = mesh.positions.len();
    prop_assert!(
        mesh.indices.iter().all(|&i| (i as usize) < n),
        "an index is out of range of {} positions",
        n
    );
    if finite_positions {
        prop_assert!(
            mesh.positions.iter().flatten().all(|c| c.is_finite()),
            "a position is not finite"
        );
    }
    for normal in &mesh.normals {
        let len = normal.iter().map(|c| c * c).sum::<f32>().sqrt();
        prop_assert!((len - 1.0).abs() < 1e-3, "normal {:?} is not unit", normal);
    }
    Ok(())
}
