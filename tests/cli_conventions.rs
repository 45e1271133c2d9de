//! The `render` binary as a Unix tool: a closed or full standard output ends it cleanly (no
//! panic), and a bad flag value is a usage error (exit 2) before anything is read or written.

mod common;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const SCENE: &str = "[image]\nwidth = 48\nheight = 36\n\
    [camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
    [[objects]]\nshape = { kind = \"sphere\", segments = 12 }\n\
    [[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n";

/// A fresh folder holding `scene.toml` and a two-image `jobs.toml`.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-conv-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    let jobs =
        "scene = \"scene.toml\"\n[[jobs]]\noutput = \"a.png\"\n[[jobs]]\noutput = \"b.png\"\n";
    std::fs::write(dir.join("jobs.toml"), jobs).unwrap();
    dir
}

/// Run `render` in `cwd` with standard output sent to `stdout`.
fn render_into(cwd: &Path, args: &[&str], stdout: Stdio) -> Output {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .current_dir(cwd)
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .env("VKSHADE_VALIDATE", "1")
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("run the render binary")
}

/// A pipe whose reading end is already closed: every write to it fails with EPIPE.
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    writer.into()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_closed_standard_output_ends_the_run_quietly() {
    let dir = folder("closed");
    for args in [
        &["scene.toml", "-o", "x.png"][..],
        &["scene.toml", "--mode", "all", "-o", "x.png"],
        &["scene.toml", "--explain"],
        &["--batch", "jobs.toml"],
    ] {
        let o = render_into(&dir, args, closed_pipe());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {:?}\n{err}", o.status);
        assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
        assert!(err.is_empty(), "{args:?} said something:\n{err}");
    }
    // The batch stopped at its first log line, after its first image; the image rendered and
    // queued for the writer behind it may be written too (src/batch/writer.rs). Nothing is
    // half-written (`out/` is --explain's default output folder, empty).
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "out")
        .collect();
    names.sort();
    assert!(
        names == ["a.png", "b.png", "jobs.toml", "scene.toml"]
            || names == ["a.png", "jobs.toml", "scene.toml"]
            || names == ["jobs.toml", "scene.toml"],
        "{names:?}"
    );
    for image in ["a.png", "b.png"] {
        if dir.join(image).exists() {
            image::open(dir.join(image)).expect("a complete image");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_full_standard_output_is_one_clear_error() {
    let dir = folder("full");
    for args in [
        &["scene.toml", "-o", "x.png"][..],
        &["--batch", "jobs.toml"],
    ] {
        let full = File::options().write(true).open("/dev/full").unwrap();
        let o = render_into(&dir, args, full.into());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {:?}\n{err}", o.status);
        assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: one line expected:\n{err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains("No space left on device"),
            "{args:?}: {err}"
        );
        assert!(
            lines[0].contains("standard output") || lines[0].contains("progress log"),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_flag_values_are_usage_errors() {
    let dir = folder("flags");
    for (args, names) in [
        (&["scene.toml", "--width", "0"][..], "--width"),
        (&["scene.toml", "--height", "0"], "--height"),
        (&["scene.toml", "--width=-3"], "--width"),
        (&["scene.toml", "--msaa", "3"], "--msaa"),
        (&["scene.toml", "--msaa", "0"], "--msaa"),
        (&["scene.toml", "--supersample", "0"], "--supersample"),
        (&["scene.toml", "--supersample", "9"], "--supersample"),
        (&["scene.toml", "--filter", "gauss"], "--filter"),
        (&["scene.toml", "--mode", "toon"], "--mode"),
        (
            &["scene.toml", "--adaptive-tolerance", "-1"],
            "--adaptive-tolerance",
        ),
        (
            &["scene.toml", "--adaptive-tolerance", "many"],
            "--adaptive-tolerance",
        ),
        (&["scene.toml", "--shard", "0/2"], "--batch"),
        (&["--batch", "jobs.toml", "--shard", "2/2"], "--shard"),
    ] {
        let o = common::run_render(&dir, args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {:?}\n{err}", o.status);
        assert!(
            err.contains(names),
            "{args:?} does not name {names}:\n{err}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    }
    // Nothing was rendered or written.
    assert!(!dir.join("out").exists() && !dir.join("a.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_into_a_full_output_fails_and_out_of_range_values_are_usage_errors() {
    let dir = folder("help-full");
    for args in [&["--help"][..], &["--version"]] {
        let full = File::options().write(true).open("/dev/full").unwrap();
        let o = render_into(&dir, args, full.into());
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("No space left on device"),
            "{}",
            stderr(&o)
        );
    }
    for args in [
        &["scene.toml", "--width", "16385"][..],
        &["scene.toml", "--height", "4294967295"],
        &["scene.toml", "--png16", "-o", "x.EXR"],
        &["scene.toml", "--max-memory", "1KiBB"],
    ] {
        let o = common::run_render(&dir, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_names_keep_their_bytes_and_impossible_names_are_refused_first() {
    use std::os::unix::ffi::OsStrExt as _;
    let dir = folder("names");
    // A name that is not UTF-8, with an escape character: the files carry its bytes.
    let name = std::ffi::OsStr::from_bytes(b"\xff\x1b[31m.png");
    let o = Command::new(env!("CARGO_BIN_EXE_render"))
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .arg("scene.toml")
        .arg("--mode")
        .arg("flat,phong")
        .arg("-o")
        .arg(name)
        .current_dir(&dir)
        .output()
        .unwrap();
    common::assert_ok(&o);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        !stdout.contains('\u{1b}'),
        "a raw escape reached stdout:\n{stdout}"
    );
    for suffix in ["-flat.png", "-phong.png", "-sheet.png"] {
        let mut file = b"\xff\x1b[31m".to_vec();
        file.extend_from_slice(suffix.as_bytes());
        let path = dir.join(std::ffi::OsStr::from_bytes(&file));
        assert!(path.is_file(), "{} is missing", path.display());
    }
    // A name ending in a slash, and one a mode suffix makes too long: refused before rendering.
    let long = format!("{}.png", "a".repeat(250));
    for args in [
        &["scene.toml", "-o", "new.png/"][..],
        &["scene.toml", "--mode", "flat,phong", "-o", &long],
    ] {
        let o = common::run_render(&dir, args);
        let err = common::assert_fails(&o);
        assert!(err.contains("slash") || err.contains("255"), "{err}");
        assert!(
            !String::from_utf8_lossy(&o.stdout).contains("flat "),
            "it rendered first"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
