//! The Python module (`python/`) and the example notebook (`examples/shading.ipynb`): pytest
//! over `python/tests` in the virtual environment `scripts/run.sh test` builds (the module
//! installed into it by `maturin develop`), under the validation layer. Fails, saying how to
//! build it, where the environment or the module is missing or older than its sources.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// The build folder the test binaries run from (`CARGO_TARGET_DIR` or `target/`).
fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("the target folder")
        .to_path_buf()
}

/// The newest modification time of the files under `dir`.
fn newest(dir: &Path) -> SystemTime {
    let mut newest = SystemTime::UNIX_EPOCH;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let entry = entry.expect("entry");
            let meta = entry.metadata().expect("metadata");
            if meta.is_dir() {
                stack.push(entry.path());
            } else {
                newest = newest.max(meta.modified().expect("mtime"));
            }
        }
    }
    newest
}

/// The README's import line, run as shown (its `target/` being this run's build folder).
#[test]
fn the_readmes_import_command_prints_the_default_scenes_shape() {
    let root = common::manifest_dir();
    let readme = std::fs::read_to_string(root.join("README.md")).expect("read README.md");
    let line = readme
        .lines()
        .find(|l| l.starts_with("target/python-venv/bin/python -c"))
        .expect("README.md shows `target/python-venv/bin/python -c ...`");
    let command = line.split(" #").next().unwrap_or(line).trim();
    let target = target_dir();
    let command = command.replacen("target/", &format!("{}/", target.display()), 1);
    let python = target.join("python-venv/bin/python");
    assert!(
        python.is_file(),
        "{} is missing: build it with `scripts/run.sh python`",
        python.display()
    );
    let o = Command::new("sh")
        .args(["-c", &command])
        .current_dir(&root)
        .env("VKSHADE_VALIDATE", "1")
        .output()
        .expect("run sh");
    assert_eq!(common::assert_ok(&o).trim(), "(600, 800, 4)", "`{command}`");
}

#[test]
fn the_python_module_and_the_notebook_pass_pytest() {
    let root = common::manifest_dir();
    let python = target_dir().join("python-venv/bin/python");
    let build = "build it with `scripts/run.sh python` (a virtual environment in \
                 target/python-venv, the module installed by maturin develop; `scripts/run.sh \
                 test` does this first)";
    assert!(python.is_file(), "{} is missing: {build}", python.display());
    let located = Command::new(&python)
        .args(["-c", "import vkshade; print(vkshade.__file__)"])
        .current_dir(&root)
        .env_remove("VKSHADE_VALIDATE")
        .output()
        .expect("run the environment's python");
    let module = common::assert_ok(&located);
    let module = Path::new(module.trim());
    // The module must be built from the sources as they are now, or the test would pass on an
    // old build.
    let built = std::fs::metadata(module)
        .and_then(|m| m.modified())
        .expect("the module's mtime");
    for sources in ["src", "glsl", "python/src"] {
        assert!(
            newest(&root.join(sources)) <= built,
            "{} is older than {sources}/: rebuild it: {build}",
            module.display()
        );
    }
    let out = target_dir().join("test-output");
    let run = Command::new(&python)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "python/tests",
        ])
        .current_dir(&root)
        .env("VKSHADE_VALIDATE", "1")
        .env("VKSHADE_TEST_OUTPUT", &out)
        .env("VKSHADE_RENDER", env!("CARGO_BIN_EXE_render"))
        .env("MPLBACKEND", "Agg")
        .output()
        .expect("run pytest");
    let stdout = common::assert_ok(&run);
    assert!(
        stdout.contains(" passed") && !stdout.contains("skipped"),
        "pytest passed nothing, or skipped:\n{stdout}"
    );
    for n in [1, 2] {
        let figure = out.join(format!("notebook-figure-{n}.png"));
        assert!(
            std::fs::metadata(&figure).is_ok_and(|m| m.len() > 10_000),
            "the notebook drew no figure {n} ({})",
            figure.display()
        );
    }
}
