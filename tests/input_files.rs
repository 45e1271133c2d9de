//! Input files are read bounded and only when they are regular files: a scene, OBJ, MTL or
//! jobs file over its size limit, and a folder, FIFO or device given as one, are refused
//! before reading with a message naming the file, its size or kind, the limit and the fix; and
//! every message prints file names escaped. No GPU needed.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use vkshade::input::{MAX_JOBS_BYTES, MAX_MTL_BYTES, MAX_OBJ_BYTES, MAX_SCENE_BYTES};
use vkshade::{batch, mesh, scene, Error};

/// A fresh, empty folder under the system temp dir for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// A sparse file of `len` bytes: instant to make, whatever its size.
fn sparse(path: &Path, len: u64) -> PathBuf {
    let file = std::fs::File::create(path).unwrap();
    file.set_len(len).unwrap();
    path.to_path_buf()
}

#[track_caller]
fn assert_refused(result: vkshade::Result<impl std::fmt::Debug>, path: &Path, needles: &[&str]) {
    let err = result.expect_err("the input must be refused");
    assert!(matches!(err, Error::Input { .. }), "{err:?}");
    let message = err.to_string();
    assert!(
        message.starts_with(&format!("{}: ", path.display())),
        "message does not start with the file: {message}"
    );
    for needle in needles {
        assert!(message.contains(needle), "lacks {needle:?}: {message}");
    }
}

#[test]
fn oversized_inputs_are_refused_before_reading() {
    let dir = temp_dir("size");
    let path = sparse(&dir.join("big.toml"), MAX_SCENE_BYTES + 1);
    assert_refused(
        scene::load(&path),
        &path,
        &[
            "is 16.0 MiB (16777217 bytes), over the 16.0 MiB limit for a scene file",
            "keep meshes in OBJ files",
        ],
    );
    let path = sparse(&dir.join("jobs.toml"), MAX_JOBS_BYTES * 2);
    assert_refused(
        batch::load(&path),
        &path,
        &[
            "is 32.0 MiB (33554432 bytes), over the 16.0 MiB limit for a jobs file",
            "split the jobs",
        ],
    );
    // 4 GiB of holes: refused from its size alone, so this takes no time.
    let path = sparse(&dir.join("huge.obj"), MAX_OBJ_BYTES + (1 << 20));
    assert_refused(
        mesh::load_obj(&path),
        &path,
        &[
            "over the 4.0 GiB limit for an OBJ file",
            "decimate the mesh",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn oversized_mtl_is_a_warning() {
    let dir = temp_dir("mtl");
    sparse(&dir.join("big.mtl"), MAX_MTL_BYTES + 1);
    let obj = dir.join("m.obj");
    std::fs::write(&obj, "mtllib big.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let loaded = mesh::load_obj(&obj).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        loaded.warnings.iter().any(|w| w
            .contains("big.mtl not loaded (is 16.0 MiB (16777217 bytes), over the 16.0 MiB limit")),
        "{:?}",
        loaded.warnings
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn folder_as_input_is_refused() {
    let dir = temp_dir("folder");
    assert_refused(
        scene::load(&dir),
        &dir,
        &["is a folder, not a regular file"],
    );
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_without_reading() {
    let zero = Path::new("/dev/zero");
    let started = Instant::now();
    assert_refused(
        scene::load(zero),
        zero,
        &[
            "is a character device, not a regular file",
            "give the path of a scene file",
        ],
    );
    assert_refused(mesh::load_obj(zero), zero, &["character device"]);
    assert_refused(batch::load(zero), zero, &["character device"]);

    // Opening a FIFO with no writer would block: it must be refused before that.
    let dir = temp_dir("fifo");
    let fifo = dir.join("pipe.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo failed");
    assert_refused(scene::load(&fifo), &fifo, &["is a FIFO (named pipe)"]);

    // Through a scene, the mesh's error names the object's field.
    let obj = dir.join("pipe.obj");
    std::process::Command::new("mkfifo")
        .arg(&obj)
        .status()
        .unwrap();
    let text = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n[[objects]]\nmesh = \"pipe.obj\"\n";
    let message = scene::parse(text, Path::new("s.toml"), &dir)
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("s.toml: objects[0].mesh: ") && message.contains("FIFO"),
        "{message}"
    );
    assert!(started.elapsed() < Duration::from_secs(10));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn file_names_are_printed_escaped() {
    let dir = temp_dir("escaped");
    // A newline and an escape sequence that would turn the terminal red.
    let path = dir.join("bad\n\u{1b}[31mname.toml");
    std::fs::write(
        &path,
        "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = 0\n",
    )
    .unwrap();
    let message = scene::load(&path).unwrap_err().to_string();
    assert!(
        message.contains("bad\\n\\u{1b}[31mname.toml: camera.fov_y_deg: "),
        "{message:?}"
    );
    assert!(!message.contains(['\n', '\u{1b}']), "{message:?}");

    // A missing file's read error, and an OBJ's own errors, too.
    let missing = dir.join("gone\u{7}.obj");
    let message = mesh::load_obj(&missing).unwrap_err().to_string();
    assert!(
        message.contains("gone\\u{7}.obj: cannot read"),
        "{message:?}"
    );
    let obj = dir.join("tab\there.obj");
    std::fs::write(&obj, "v 0 0 0\n").unwrap();
    let message = mesh::load_obj(&obj).unwrap_err().to_string();
    assert!(
        message.contains("tab\\there.obj: has no triangle faces"),
        "{message:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
