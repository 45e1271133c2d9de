//! Where the project's own files are: the repository's root, above this crate's folder, holds
//! BENCHMARKS.md, STABILITY.md and assets/ (meshes, report sections, figures, the plots' font),
//! wherever `bench` runs from.

use std::path::Path;

/// The repository's root, the folder of the workspace that holds `bench/`.
pub fn root() -> &'static Path {
    // CARGO_MANIFEST_DIR is the absolute path of <root>/bench, which has a parent.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the bench crate's folder is inside the repository")
}
