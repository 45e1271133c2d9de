//! What `render` does to the files it writes, and to what is in their place: names that are
//! not regular files (a FIFO, a link to /dev/null, a folder) are refused before any work,
//! links to files are written through; a set of files (`--mode all`) appears whole or not at
//! all; SIGINT and SIGTERM mid-write remove the temporary files, then end the process by that
//! signal (a shell reports 130 and 143). The
//! moment between writing the temporary files and renaming them is held open by the testing
//! aid `VKSHADE_TEST_PAUSE_WRITES` (see `output::write`), so nothing here depends on timing.

mod common;

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use vkshade::output::TEST_PAUSE_VARIABLE;

/// A fresh, empty folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

const SMALL: [&str; 5] = ["--width", "40", "--height", "30", "--validate"];

fn with_small<'a>(args: &[&'a str]) -> Vec<&'a str> {
    args.iter().copied().chain(SMALL).collect()
}

use common::assert_fails;

/// The temporary files (`.NAME.XXXXXX.tmp`) in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

/// `render` started with the pause marker `marker` set, its output captured.
fn spawn_paused(dir: &Path, marker: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .args(args)
        .current_dir(dir)
        .env_remove("VKSHADE_VALIDATE")
        .env(TEST_PAUSE_VARIABLE, marker)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start render")
}

/// Wait until `child` has written its temporary files and paused (it wrote `marker`); their
/// names.
fn wait_for_pause(child: &mut Child, marker: &Path) -> Vec<PathBuf> {
    let start = Instant::now();
    while !marker.exists() {
        if let Some(status) = child.try_wait().expect("poll render") {
            panic!("render ended ({status}) before it paused");
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "render never paused"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The marker is written whole before the pause, but give a slow write a moment.
    std::thread::sleep(Duration::from_millis(50));
    let names = std::fs::read_to_string(marker).expect("read the marker");
    names.lines().map(PathBuf::from).collect()
}

#[test]
fn names_that_are_not_regular_files_are_refused_and_links_are_written_through() {
    let dir = temp_dir("targets");
    let fifo = dir.join("pipe.png");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success(), "mkfifo failed");
    std::os::unix::fs::symlink("/dev/null", dir.join("null.png")).unwrap();
    std::fs::create_dir(dir.join("folder.png")).unwrap();
    for (name, what) in [
        ("pipe.png", "FIFO"),
        ("null.png", "character device"),
        ("folder.png", "a folder"),
    ] {
        // Refused before any work (the device is never opened).
        let err = assert_fails(&common::run_render(&dir, &with_small(&["-o", name])));
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
        assert!(err.contains("regular file"), "{name}: {err}");
        assert!(!err.contains("validation"), "{err}");
    }
    std::fs::create_dir(dir.join("x-sheet.png")).unwrap();
    let err = assert_fails(&common::run_render(
        &dir,
        &with_small(&["-o", "x.png", "--mode", "flat,phong"]),
    ));
    assert!(
        err.contains("x-sheet.png") && err.contains("a folder"),
        "{err}"
    );
    assert!(
        !dir.join("x-flat.png").exists(),
        "a file of the set was written"
    );
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    assert!(std::fs::symlink_metadata(dir.join("null.png"))
        .unwrap()
        .file_type()
        .is_symlink());

    // A link to a file: the file gets the image, the link stays a link.
    std::fs::create_dir(dir.join("real")).unwrap();
    std::fs::write(dir.join("real/image.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/image.png", dir.join("latest.png")).unwrap();
    common::assert_ok(&common::run_render(
        &dir,
        &with_small(&["-o", "latest.png"]),
    ));
    assert!(std::fs::symlink_metadata(dir.join("latest.png"))
        .unwrap()
        .file_type()
        .is_symlink());
    let image = image::open(dir.join("real/image.png")).expect("the link's file is the image");
    assert_eq!((image.width(), image.height()), (40, 30));
    assert!(temporaries(&dir).is_empty() && temporaries(&dir.join("real")).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_set_that_fails_half_way_leaves_every_old_file_as_it_was() {
    let dir = temp_dir("set");
    let names = [
        "b-flat.png",
        "b-gouraud.png",
        "b-phong.png",
        "b-quadratic.png",
        "b-adaptive.png",
        "b-sheet.png",
    ];
    for name in names {
        std::fs::write(dir.join(name), format!("old {name}")).unwrap();
    }
    let marker = dir.join("paused");
    let mut child = spawn_paused(
        &dir,
        &marker,
        &with_small(&["--mode", "all", "-o", "b.png"]),
    );
    let staged = wait_for_pause(&mut child, &marker);
    assert_eq!(staged.len(), names.len(), "{staged:?}");
    // While paused, the fourth file's name becomes a folder that a rename cannot replace.
    std::fs::remove_file(dir.join("b-quadratic.png")).unwrap();
    std::fs::create_dir_all(dir.join("b-quadratic.png/in-the-way")).unwrap();
    std::fs::remove_file(&marker).unwrap();
    let o = child.wait_with_output().expect("wait for render");
    let err = assert_fails(&o);
    assert!(err.contains("b-quadratic.png"), "{err}");
    for name in names.iter().filter(|n| **n != "b-quadratic.png") {
        let now = std::fs::read_to_string(dir.join(name)).unwrap();
        assert_eq!(now, format!("old {name}"), "{name} was not put back");
    }
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));

    // Without the obstacle the whole set is replaced.
    std::fs::remove_dir_all(dir.join("b-quadratic.png")).unwrap();
    common::assert_ok(&common::run_render(
        &dir,
        &with_small(&["--mode", "all", "-o", "b.png"]),
    ));
    for name in names {
        image::open(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigint_and_sigterm_mid_write_remove_the_temporary_files() {
    let dir = temp_dir("signals");
    // The longest name a file may have (255 bytes): its temporary file's name must fit too.
    let long = "n".repeat(251) + ".png";
    for (signal, number, name) in [("INT", 2, "s.png"), ("TERM", 15, long.as_str())] {
        std::fs::write(dir.join(name), b"old").unwrap();
        let marker = dir.join("paused");
        let mut child = spawn_paused(&dir, &marker, &with_small(&["-o", name]));
        let staged = wait_for_pause(&mut child, &marker);
        assert_eq!(staged.len(), 1);
        assert!(staged[0].exists(), "{} is not there", staged[0].display());
        // The shell's own kill: no package beyond sh needed.
        let sent = Command::new("sh")
            .args(["-c", &format!("kill -{signal} {}", child.id())])
            .status()
            .expect("kill");
        assert!(sent.success());
        let o = child.wait_with_output().expect("wait for render");
        // Ended by the signal itself, after its clean-up: a shell reports 128 + its number.
        assert_eq!(
            o.status.signal(),
            Some(number),
            "SIG{signal}: {}\n{}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            !staged[0].exists(),
            "SIG{signal} left {}",
            staged[0].display()
        );
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
        assert_eq!(std::fs::read(dir.join(name)).unwrap(), b"old");
        std::fs::remove_file(&marker).unwrap();
    }
    let _ = std::fs::remove_dir_all(&dir);
}
