//! The `render` binary end to end: exit codes, messages, and the files it writes (or, on bad
//! input, leaves alone). Rendering tests need Vulkan (lavapipe will do); the others fail before
//! any device is opened.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

/// A fresh, empty folder for one test, under the system temp dir.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Run `render` with `args` in `cwd`.
fn render(cwd: &Path, args: &[&str]) -> Output {
    common::run_render(cwd, args)
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts success, printing both streams otherwise.
#[track_caller]
fn assert_ok(o: &Output) {
    common::assert_ok(o);
}

use common::assert_fails;

fn path_str(p: &Path) -> &str {
    p.to_str().expect("temp paths are UTF-8")
}

fn decode(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()))
        .to_rgb8()
}

fn size(path: &Path) -> (u32, u32) {
    decode(path).dimensions()
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const BAD_SCENE: &str = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n\n\
    [[lights]]\nkind = \"point\"\nposition = [0, 2, 2]\nattenuation = [0, 0, 0]\n";

#[test]
fn default_scene_renders_under_validation() {
    let dir = temp_dir("default");
    let out = dir.join("a.png");
    let o = render(&dir, &["--validate", "-o", path_str(&out)]);
    assert_ok(&o);
    assert!(
        stdout(&o).contains(path_str(&out)),
        "stdout does not name {}:\n{}",
        out.display(),
        stdout(&o)
    );
    let img = decode(&out);
    assert_eq!(img.dimensions(), (800, 600));
    let raw = img.as_raw();
    let mean = raw.iter().map(|&v| v as f64).sum::<f64>() / raw.len() as f64;
    assert!(mean > 20.0, "image is nearly black: mean {mean:.1}/255");
    let first = img.get_pixel(0, 0);
    let differ = img.pixels().filter(|p| *p != first).count();
    assert!(
        differ > img.pixels().len() / 10,
        "image is nearly uniform: only {differ} pixels differ from the corner"
    );
    // Written atomically: no temporary file left beside it.
    assert_eq!(listing(&dir), ["a.png"]);
    // An 8-bit linear PNG is rendered into the 8-bit target, and says so.
    assert!(
        stdout(&o).contains("8-bit unorm color target"),
        "{}",
        stdout(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn explain_names_the_color_target_each_output_needs() {
    let dir = temp_dir("explain-target");
    for (args, needle) in [
        (
            &["--explain"][..],
            "color target: 8-bit unorm, for an 8-bit linear PNG",
        ),
        (
            &["--explain", "--encoding", "srgb"][..],
            "color target: 16-bit unorm",
        ),
        (
            &["--explain", "--png16"][..],
            "color target: 16-bit unorm, for a 16-bit PNG",
        ),
        (
            &["--explain", "-o", "x.exr"][..],
            "color target: 32-bit float, for a float file",
        ),
        (
            &["--explain", "--msaa", "4"][..],
            "color target: 32-bit float",
        ),
        (
            &["--explain", "--generic"][..],
            "(--generic keeps every feature on)",
        ),
    ] {
        let o = render(&dir, args);
        assert_ok(&o);
        assert!(stdout(&o).contains(needle), "{args:?}:\n{}", stdout(&o));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mode_all_writes_each_mode_and_a_sheet() {
    let dir = temp_dir("all");
    let out = dir.join("b.png");
    let o = render(
        &dir,
        &[
            "--mode",
            "all",
            "-o",
            path_str(&out),
            "--width",
            "160",
            "--height",
            "120",
            "--validate",
        ],
    );
    assert_ok(&o);
    for mode in ["flat", "gouraud", "phong", "quadratic", "adaptive"] {
        assert_eq!(
            size(&dir.join(format!("b-{mode}.png"))),
            (160, 120),
            "{mode}"
        );
    }
    assert_eq!(size(&dir.join("b-sheet.png")), (5 * 160 + 4 * 4, 24 + 120));
    assert_eq!(
        listing(&dir),
        [
            "b-adaptive.png",
            "b-flat.png",
            "b-gouraud.png",
            "b-phong.png",
            "b-quadratic.png",
            "b-sheet.png"
        ],
        "only the suffixed files, and no b.png"
    );
    // The modes shade differently.
    let flat = decode(&dir.join("b-flat.png"));
    let phong = decode(&dir.join("b-phong.png"));
    assert_ne!(
        flat.as_raw(),
        phong.as_raw(),
        "flat and phong are identical"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scene_fails_and_leaves_output_alone() {
    let dir = temp_dir("bad-scene");
    let scene = dir.join("lamp.toml");
    std::fs::write(&scene, BAD_SCENE).unwrap();
    let out = dir.join("keep.png");
    let before = b"not a png, and it must stay exactly like this".to_vec();
    std::fs::write(&out, &before).unwrap();

    let o = render(&dir, &[path_str(&scene), "-o", path_str(&out)]);
    let err = assert_fails(&o);
    assert!(err.contains(path_str(&scene)), "no file name:\n{err}");
    assert!(err.contains("lights[0].attenuation"), "no field:\n{err}");
    assert!(err.contains("use [1, 0, 0]"), "no fix:\n{err}");
    assert_eq!(std::fs::read(&out).unwrap(), before, "output file changed");
    assert_eq!(listing(&dir), ["keep.png", "lamp.toml"]);

    // The same with --mode all: none of the suffixed files appear.
    let o = render(
        &dir,
        &[path_str(&scene), "--mode", "all", "-o", path_str(&out)],
    );
    assert_fails(&o);
    assert_eq!(std::fs::read(&out).unwrap(), before, "output file changed");
    assert_eq!(listing(&dir), ["keep.png", "lamp.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn toml_syntax_error_names_file_and_line() {
    let dir = temp_dir("syntax");
    let scene = dir.join("broken.toml");
    std::fs::write(&scene, "[camera\neye = [0, 0, 5]\n").unwrap();
    let o = render(&dir, &["broken.toml", "-o", "x.png"]);
    let err = assert_fails(&o);
    assert!(err.contains("broken.toml: line 1, column"), "{err}");
    assert_eq!(listing(&dir), ["broken.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_output_folder_fails_and_creates_nothing() {
    let dir = temp_dir("no-folder");
    let folder = dir.join("does-not-exist");
    let out = folder.join("x.png");
    let o = render(
        &dir,
        &["-o", path_str(&out), "--width", "16", "--height", "16"],
    );
    let err = assert_fails(&o);
    assert!(
        err.contains(&format!("folder {} does not exist", folder.display())),
        "the folder is not named:\n{err}"
    );
    assert!(err.contains("create it first"), "no fix:\n{err}");
    assert_eq!(
        err.matches("does not exist").count(),
        1,
        "the cause is repeated:\n{err}"
    );
    assert!(!folder.exists(), "the folder was created");
    assert!(
        listing(&dir).is_empty(),
        "files appeared: {:?}",
        listing(&dir)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bogus_mode_names_the_valid_ones() {
    let dir = temp_dir("bogus-mode");
    let o = render(&dir, &["--mode", "bogus", "-o", "x.png"]);
    // A bad command line is exit 2 (clap's usage error), as the README documents.
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for word in ["bogus", "flat", "gouraud", "phong", "all"] {
        assert!(err.contains(word), "{word:?} missing:\n{err}");
    }
    assert!(listing(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_scene_file_is_named() {
    let dir = temp_dir("missing-scene");
    let o = render(&dir, &["nowhere.toml", "-o", "x.png"]);
    let err = assert_fails(&o);
    assert!(err.contains("nowhere.toml: cannot read"), "{err}");
    assert_eq!(
        err.matches("os error").count(),
        1,
        "the cause is repeated:\n{err}"
    );
    assert!(listing(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn zero_width_override_is_rejected() {
    let dir = temp_dir("zero-width");
    let o = render(&dir, &["--width", "0", "-o", "x.png"]);
    // A usage error: exit 2, naming the flag and its range (tests/cli_conventions.rs has more).
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("'0' for '--width") && err.contains("1.."),
        "{err}"
    );
    assert!(listing(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_command_line_exits_2() {
    let dir = temp_dir("bad-flag");
    let o = render(&dir, &["--no-such-flag"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--no-such-flag"), "{}", stderr(&o));
    let o = render(&dir, &["--width", "wide"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(listing(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_mentions_examples_and_exit_codes() {
    let dir = temp_dir("help");
    let o = render(&dir, &["--help"]);
    assert_ok(&o);
    let help = stdout(&o);
    assert!(help.contains("Examples:"), "{help}");
    assert!(help.contains("--mode all"), "{help}");
    assert!(help.contains("Exit codes:"), "{help}");
    assert!(help.contains("0 success"), "{help}");
    assert!(help.contains("2 bad command line"), "{help}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_output_goes_to_out_folder() {
    let dir = temp_dir("default-out");
    let o = render(&dir, &["--width", "32", "--height", "24"]);
    assert_ok(&o);
    let out = dir.join("out/default.png");
    assert_eq!(size(&out), (32, 24));
    assert!(
        stdout(&o).contains("out/default.png"),
        "stdout does not name the file:\n{}",
        stdout(&o)
    );
    assert_eq!(listing(&dir.join("out")), ["default.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_output_is_named_after_the_scene() {
    let dir = temp_dir("scene-name");
    let scene = dir.join("lamp.toml");
    std::fs::write(
        &scene,
        "[image]\nwidth = 24\nheight = 16\n\
         [camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n\
         [[objects]]\nshape = { kind = \"sphere\", segments = 8 }\n\
         [[lights]]\nkind = \"point\"\nposition = [0, 2, 4]\n",
    )
    .unwrap();
    let o = render(&dir, &["lamp.toml"]);
    assert_ok(&o);
    assert_eq!(size(&dir.join("out/lamp.png")), (24, 16));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn image_larger_than_the_device_allows_is_refused() {
    let dir = temp_dir("too-large");
    // Past the scene format's 16384 a side, the flag itself is refused (exit 2); the device's
    // own, smaller limit is refused with its figure (tests/vulkan_limits.rs lowers it).
    let o = render(&dir, &["--width", "20000", "--height", "8", "-o", "x.png"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1..=16384"), "{err}");
    assert!(listing(&dir).is_empty(), "something was written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn non_utf8_paths_work_or_fail_cleanly() {
    use std::os::unix::ffi::OsStrExt;
    let dir = temp_dir("non-utf8");
    let name = std::ffi::OsStr::from_bytes(b"bad-\xff-name.toml");
    // A scene file that does not exist, named with invalid UTF-8: a clean error naming it.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_render"))
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .current_dir(&dir)
        .arg(name)
        .args(["-o", "x.png"])
        .output()
        .expect("run render");
    let err = assert_fails(&o);
    assert!(err.contains("bad-") && err.contains("cannot read"), "{err}");
    // An output path with invalid UTF-8 is just a path: the image is written there.
    let out = std::ffi::OsStr::from_bytes(b"out-\xfe.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_render"))
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .current_dir(&dir)
        .args(["--width", "32", "--height", "24", "-o"])
        .arg(out)
        .output()
        .expect("run render");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join(out).is_file(), "the image was not written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs render with extra environment variables, in `cwd`.
fn render_env(cwd: &Path, env: &[(&str, &str)], args: &[&str]) -> Output {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_render"));
    command.current_dir(cwd).args(args);
    command.env("VKSHADE_CACHE_DIR", common::cache_dir());
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().expect("run render")
}

#[test]
fn missing_vulkan_pieces_name_the_package_to_install() {
    let dir = temp_dir("missing-pieces");
    // No driver: the loader finds no ICD manifest.
    let none = "/nonexistent/vkshade-no-driver.json";
    let o = render_env(
        &dir,
        &[("VK_ICD_FILENAMES", none), ("VK_DRIVER_FILES", none)],
        &["-o", "x.png"],
    );
    let err = assert_fails(&o);
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    // No validation layer: the loader looks for explicit layers only in VK_LAYER_PATH.
    let o = render_env(
        &dir,
        &[("VK_LAYER_PATH", "/nonexistent")],
        &["--validate", "-o", "x.png"],
    );
    let err = assert_fails(&o);
    assert!(err.contains("vulkan-validationlayers"), "{err}");
    // No device of that name: the error lists the devices there are.
    let o = render(&dir, &["--device", "no-such-gpu", "-o", "x.png"]);
    let err = assert_fails(&o);
    assert!(
        err.contains("no-such-gpu") && err.contains("found:"),
        "{err}"
    );
    assert!(listing(&dir).is_empty(), "something was written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `bench --scene FILE`: one JSON line with the peer's fields, times that add up, the mode asked.
#[test]
fn bench_times_one_scene_in_steady_state() {
    let o = std::process::Command::new(common::bench_binary())
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .args([
            "--scene",
            "assets/scenes/default.toml",
            "--frames",
            "3",
            "--mode",
            "flat",
        ])
        .current_dir(common::manifest_dir())
        .env_remove("VKSHADE_VALIDATE")
        .output()
        .expect("run bench");
    let out = common::assert_ok(&o);
    let line: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON line");
    for field in [
        "load_ms",
        "setup_ms",
        "upload_pipeline_ms",
        "first_frame_ms",
        "frame_readback_ms_median",
        "frame_readback_ms_min",
        "frame_readback_ms_mean",
        "submit_to_fence_ms_median",
        "readback_copy_ms_median",
    ] {
        let v = line[field]
            .as_f64()
            .unwrap_or_else(|| panic!("{field} in {out}"));
        assert!(v.is_finite() && v >= 0.0, "{field} = {v}");
    }
    let f = |k: &str| line[k].as_f64().unwrap();
    assert!(f("frame_readback_ms_min") <= f("frame_readback_ms_median"));
    assert!(f("submit_to_fence_ms_median") <= f("frame_readback_ms_median") + 1e-3);
    assert_eq!(line["frames"], 3);
    assert_eq!(line["shading"], "flat");
    assert_eq!(
        (line["width"].as_u64(), line["height"].as_u64()),
        (Some(800), Some(600))
    );
    assert!(line["triangles"].as_u64().unwrap() > 1000, "{out}");
    // A bad mode is a usage error that names the modes.
    let o = std::process::Command::new(common::bench_binary())
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .args(["--scene", "assets/scenes/default.toml", "--mode", "toon"])
        .current_dir(common::manifest_dir())
        .output()
        .expect("run bench");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("flat, gouraud, phong, quadratic"),
        "{}",
        stderr(&o)
    );
}
