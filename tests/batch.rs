//! `render --batch`: one context and reused renderers across jobs, animations as numbered
//! frames, shards that cover a batch exactly once, idempotent reruns, GNU parallel running the
//! README's example, and clear errors for bad jobs files. GPU runs are validation-clean.

use std::collections::BTreeMap;
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

use vkshade::batch::{self, Options, Summary};
use vkshade::gpu::ContextOptions;

/// A small scene: a sphere, a point light and a directional light.
const SCENE: &str = "[image]\nwidth = 64\nheight = 48\n\
    [camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
    [[objects]]\nshape = { kind = \"sphere\", segments = 24 }\n\
    [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n\
    [[lights]]\nkind = \"directional\"\ndirection = [0.0, -1.0, -0.5]\n";

/// A second scene, a torus, for a batch over two scene files.
const TORUS: &str = "[image]\nwidth = 64\nheight = 48\n\
    [camera]\neye = [0.0, 2.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
    [[objects]]\nshape = { kind = \"torus\", segments = 24 }\n\
    [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n";

/// Seven images on one scene: camera and light overrides, another mode, and a 4-frame
/// turntable.
const JOBS: &str = "scene = \"scene.toml\"\noutput_dir = \"out\"\n\n\
    [[jobs]]\noutput = \"plain.png\"\n\n\
    [[jobs]]\noutput = \"left.png\"\ncamera = { eye = [-3.0, 1.0, 3.0] }\n\n\
    [[jobs]]\noutput = \"lamp.png\"\nlights = [{ index = 0, position = [-2.0, 3.0, 4.0] }]\n\n\
    [[jobs]]\noutput = \"gouraud.png\"\nmode = \"gouraud\"\n\n\
    [[jobs]]\noutput = \"spin.png\"\nframes = 3\norbit = {}\n";

/// A fresh, empty folder for one test, holding scene.toml and torus.toml.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-batch-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    std::fs::write(dir.join("scene.toml"), SCENE).expect("write scene");
    std::fs::write(dir.join("torus.toml"), TORUS).expect("write scene");
    dir
}

fn write_jobs(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("jobs.toml");
    std::fs::write(&path, text).expect("write jobs");
    path
}

/// Run `render` with `args` in `cwd`.
fn render(cwd: &Path, args: &[&str]) -> Output {
    common::run_render(cwd, args)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[track_caller]
fn assert_ok(o: &Output) -> String {
    common::assert_ok(o)
}

/// The outputs a run's stdout says it wrote (lines `image ... ms  -> PATH`).
fn rendered(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| l.starts_with("image "))
        .filter_map(|l| l.split("-> ").nth(1))
        .map(|p| p.trim().to_string())
        .collect()
}

/// Every file under `dir`, relative to it, sorted.
fn files(dir: &Path) -> Vec<String> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).expect("read dir") {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                walk(&path, root, out);
            } else {
                let rel = path.strip_prefix(root).expect("under root");
                out.push(rel.to_string_lossy().into_owned());
            }
        }
    }
    let mut out = Vec::new();
    if dir.is_dir() {
        walk(dir, dir, &mut out);
    }
    out.sort();
    out
}

fn decode(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()))
        .to_rgb8()
}

/// The largest channel difference between two image files of the same size.
fn max_diff(a: &Path, b: &Path) -> u8 {
    image_diff(&decode(a), &decode(b))
}

fn image_diff(a: &image::RgbImage, b: &image::RgbImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions());
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

const IMAGES: [&str; 7] = [
    "gouraud.png",
    "lamp.png",
    "left.png",
    "plain.png",
    "spin-0000.png",
    "spin-0001.png",
    "spin-0002.png",
];

/// IMAGES in the order the jobs file lists them, which is the order shards count in.
const FILE_ORDER: [&str; 7] = [
    "plain.png",
    "left.png",
    "lamp.png",
    "gouraud.png",
    "spin-0000.png",
    "spin-0001.png",
    "spin-0002.png",
];

fn validating() -> Options {
    Options {
        context: ContextOptions {
            validate: true,
            ..ContextOptions::default()
        },
        ..Options::default()
    }
}

#[test]
fn batch_reuses_one_context_and_renderer_across_jobs() {
    let dir = temp_dir("reuse");
    let mut b = batch::load(&write_jobs(&dir, JOBS)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.images.len(), 7);
    assert_eq!(b.scenes.len(), 1, "one scene file, loaded once");
    let summary =
        batch::run(&mut b, &validating(), &mut |_| Ok(())).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        summary,
        Summary {
            images: 7,
            rendered: 7,
            skipped: 0,
            redone: 0,
            contexts: 1,
            renderers: 1
        },
        "one renderer serves every camera, light position and mode of one scene and size"
    );
    assert_eq!(files(&dir.join("out")), IMAGES, "no temporary files left");
    // Every override shows; the turntable starts at the scene's own camera.
    let out = dir.join("out");
    for name in IMAGES {
        assert_eq!(decode(&out.join(name)).dimensions(), (64, 48));
        let d = max_diff(&out.join(name), &out.join("plain.png"));
        match name {
            "plain.png" | "spin-0000.png" => assert!(d <= 1, "{name} differs from plain.png"),
            _ => assert!(d > 4, "{name} looks like plain.png"),
        }
    }

    // Another scene file and another size each need their own renderer, on the same context.
    let dir = temp_dir("reuse-two");
    let jobs = "[[jobs]]\nscene = \"scene.toml\"\noutput = \"a.png\"\n\n\
        [[jobs]]\nscene = \"torus.toml\"\noutput = \"b.png\"\n\n\
        [[jobs]]\nscene = \"scene.toml\"\noutput = \"c.png\"\ncamera = { eye = [0.0, 3.0, 3.0] }\n\n\
        [[jobs]]\nscene = \"scene.toml\"\noutput = \"d.png\"\nwidth = 32\n";
    let mut b = batch::load(&write_jobs(&dir, jobs)).unwrap_or_else(|e| panic!("{e}"));
    let summary =
        batch::run(&mut b, &validating(), &mut |_| Ok(())).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((summary.contexts, summary.renderers), (1, 3));
    assert_eq!(decode(&dir.join("d.png")).dimensions(), (32, 48));
}

/// Images are written on a thread beside the rendering: a write that fails still stops the
/// batch there, the images before it are written whole and logged, and none after it is written.
/// The failure is made at a known moment: a.png's write pauses (the test aid of
/// `output::write`) while a file takes the name b.png's folder needs.
#[test]
fn a_failed_write_stops_the_batch_with_the_images_before_it_written() {
    let dir = temp_dir("failed-write");
    let jobs = "scene = \"scene.toml\"\n\
        [[jobs]]\noutput = \"a.png\"\n\n[[jobs]]\noutput = \"sub/b.png\"\n\n\
        [[jobs]]\noutput = \"c.png\"\n\n[[jobs]]\noutput = \"d.png\"\n";
    let jobs = write_jobs(&dir, jobs);
    let marker = dir.join("paused");
    let child = Command::new(env!("CARGO_BIN_EXE_render"))
        .args(["--batch", jobs.to_str().unwrap(), "--validate"])
        .current_dir(&dir)
        .env(vkshade::output::TEST_PAUSE_VARIABLE, &marker)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start render");
    let start = std::time::Instant::now();
    while !marker.exists() {
        assert!(start.elapsed().as_secs() < 60, "a.png's write never paused");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::fs::write(dir.join("sub"), "a file where b.png's folder goes").unwrap();
    std::fs::remove_file(&marker).unwrap();
    let o = child.wait_with_output().unwrap();
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert!(!o.status.success(), "the batch must fail:\n{stdout}");
    assert!(stderr.contains("b.png"), "names the output: {stderr}");
    assert_eq!(decode(&dir.join("a.png")).dimensions(), (64, 48));
    assert!(!dir.join("c.png").exists() && !dir.join("d.png").exists());
    let logged = rendered(&stdout);
    assert!(
        logged.len() == 1 && logged[0].ends_with("/a.png"),
        "only a.png is logged:\n{stdout}"
    );
}

#[test]
fn batch_images_match_single_renders() {
    let dir = temp_dir("match");
    let o = render(&dir, &["--batch", "jobs.toml", "--validate"]);
    assert!(!o.status.success(), "no jobs.toml yet");
    write_jobs(&dir, JOBS);
    assert_ok(&render(&dir, &["--batch", "jobs.toml", "--validate"]));
    let out = dir.join("out");
    assert_ok(&render(&dir, &["scene.toml", "-o", "single.png"]));
    assert_ok(&render(
        &dir,
        &[
            "scene.toml",
            "-o",
            "single-gouraud.png",
            "--mode",
            "gouraud",
        ],
    ));
    assert!(max_diff(&out.join("plain.png"), &dir.join("single.png")) <= 1);
    assert!(max_diff(&out.join("gouraud.png"), &dir.join("single-gouraud.png")) <= 1);
    // A turntable's default orbit starts at the scene's own camera.
    assert!(max_diff(&out.join("spin-0000.png"), &dir.join("single.png")) <= 1);
}

#[test]
fn batch_images_keep_their_scenes_encoding() {
    let dir = temp_dir("encoding");
    let srgb = SCENE.replacen("[image]\n", "[image]\nencoding = \"srgb\"\n", 1);
    std::fs::write(dir.join("srgb.toml"), srgb).expect("write scene");
    write_jobs(
        &dir,
        "scene = \"srgb.toml\"\noutput_dir = \"out\"\n[[jobs]]\noutput = \"srgb.png\"\n",
    );
    assert_ok(&render(&dir, &["--batch", "jobs.toml", "--validate"]));
    assert_ok(&render(&dir, &["srgb.toml", "-o", "single-srgb.png"]));
    assert_ok(&render(&dir, &["scene.toml", "-o", "linear.png"]));
    let batch = dir.join("out/srgb.png");
    assert!(max_diff(&batch, &dir.join("single-srgb.png")) <= 1);
    // sRGB encoding lifts the dim flank by far more than a step.
    assert!(max_diff(&batch, &dir.join("linear.png")) > 20);
}

#[test]
fn rerun_skips_existing_outputs_and_rerenders_deleted_ones() {
    let dir = temp_dir("rerun");
    write_jobs(&dir, JOBS);
    let first = assert_ok(&render(&dir, &["--batch", "jobs.toml"]));
    assert_eq!(rendered(&first).len(), 7, "{first}");
    let out = dir.join("out");
    let stamp = |name: &str| -> (SystemTime, Vec<u8>) {
        let p = out.join(name);
        let modified = std::fs::metadata(&p)
            .and_then(|m| m.modified())
            .expect("mtime");
        (modified, std::fs::read(&p).expect("read"))
    };
    let before: BTreeMap<_, _> = IMAGES.iter().map(|n| (*n, stamp(n))).collect();

    let again = assert_ok(&render(&dir, &["--batch", "jobs.toml"]));
    assert!(rendered(&again).is_empty(), "{again}");
    assert!(
        again.contains("0 rendered, 7 skipped; 0 Vulkan context(s)"),
        "a complete batch does not even open the device:\n{again}"
    );
    let after: BTreeMap<_, _> = IMAGES.iter().map(|n| (*n, stamp(n))).collect();
    assert_eq!(before, after, "a rerun changed an output");

    // A deleted output is rendered again; a stale temporary file (a killed run's) is ignored.
    std::fs::remove_file(out.join("spin-0001.png")).unwrap();
    std::fs::remove_file(out.join("lamp.png")).unwrap();
    std::fs::write(out.join(".lamp.png.4242.tmp"), b"truncated").unwrap();
    let third = assert_ok(&render(&dir, &["--batch", "jobs.toml"]));
    let mut redone = rendered(&third);
    redone.sort();
    assert_eq!(redone, ["out/lamp.png", "out/spin-0001.png"], "{third}");
    let lamp = image::load_from_memory(&before["lamp.png"].1)
        .expect("decode")
        .to_rgb8();
    assert!(image_diff(&decode(&out.join("lamp.png")), &lamp) <= 1);
    for name in IMAGES
        .iter()
        .filter(|n| !["lamp.png", "spin-0001.png"].contains(n))
    {
        assert_eq!(stamp(name), before[name], "{name} was rewritten");
    }
}

#[test]
fn rerun_renders_again_over_empty_truncated_and_wrong_size_outputs() {
    let dir = temp_dir("resume");
    write_jobs(&dir, JOBS);
    assert_ok(&render(&dir, &["--batch", "jobs.toml"]));
    let out = dir.join("out");
    let before: BTreeMap<_, _> = IMAGES
        .iter()
        .map(|n| (*n, std::fs::read(out.join(n)).expect("read")))
        .collect();
    // A killed copy's 0-byte file, a truncated one, and a whole image of another size.
    std::fs::write(out.join("left.png"), b"").unwrap();
    let plain = &before["plain.png"];
    std::fs::write(out.join("plain.png"), &plain[..plain.len() / 2]).unwrap();
    image::RgbImage::new(10, 10)
        .save(out.join("lamp.png"))
        .unwrap();
    let again = assert_ok(&render(&dir, &["--batch", "jobs.toml", "--validate"]));
    let mut redone = rendered(&again);
    redone.sort();
    assert_eq!(
        redone,
        ["out/lamp.png", "out/left.png", "out/plain.png"],
        "{again}"
    );
    for (name, why) in [
        ("left.png", "is empty"),
        ("plain.png", "does not decode"),
        ("lamp.png", "is 10×10, not 64×48"),
    ] {
        assert!(
            again.contains(&format!("incomplete          out/{name}: {why}")),
            "{name}: {again}"
        );
    }
    for name in IMAGES {
        let old = image::load_from_memory(&before[name]).unwrap().to_rgb8();
        assert!(image_diff(&decode(&out.join(name)), &old) <= 1, "{name}");
    }
    assert_eq!(files(&out), IMAGES, "no temporary files left");
}

#[test]
fn batch_writes_each_output_in_the_format_its_name_asks_for() {
    let dir = temp_dir("formats");
    let jobs = "scene = \"scene.toml\"\n\
        [[jobs]]\noutput = \"a.png\"\n\
        [[jobs]]\noutput = \"a.exr\"\n\
        [[jobs]]\noutput = \"a.pfm\"\n\
        [[jobs]]\noutput = \"spin.EXR\"\nframes = 2\norbit = {}\n";
    let file = write_jobs(&dir, jobs);
    let mut b = batch::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let s = batch::run(&mut b, &validating(), &mut |_| Ok(())).unwrap_or_else(|e| panic!("{e}"));
    // The PNG renders into an 8-bit target, the float files share the float one.
    assert_eq!((s.rendered, s.renderers), (5, 2), "{s:?}");
    let guessed = |name: &str| {
        image::ImageReader::open(dir.join(name))
            .unwrap()
            .with_guessed_format()
            .unwrap()
            .format()
    };
    assert_eq!(guessed("a.png"), Some(image::ImageFormat::Png));
    for name in ["a.exr", "spin-0000.EXR", "spin-0001.EXR"] {
        assert_eq!(guessed(name), Some(image::ImageFormat::OpenExr), "{name}");
    }
    let png = decode(&dir.join("a.png"));
    let exr = image::open(dir.join("a.exr")).unwrap().into_rgba32f();
    let pfm = vkshade::output::decode_pfm(&std::fs::read(dir.join("a.pfm")).unwrap()).unwrap();
    assert_eq!((pfm.width, pfm.height), png.dimensions());
    for (x, y, p) in png.enumerate_pixels() {
        let e = exr.get_pixel(x, y);
        let f = pfm.pixel(x, y);
        for c in 0..3 {
            assert!((e[c] * 255.0 - f32::from(p[c])).abs() <= 1.0, "({x}, {y})");
            assert_eq!(e[c].to_bits(), f[c].to_bits(), "({x}, {y})");
        }
    }
    // Each is whole in its own format: a rerun skips them all.
    let mut b = batch::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let s = batch::run(&mut b, &validating(), &mut |_| Ok(())).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.skipped, s.contexts), (5, 0), "{s:?}");
}

#[test]
fn outputs_that_name_one_file_collide_however_spelled() {
    let dir = temp_dir("identity");
    let top = "scene = \"scene.toml\"\n";
    let two =
        |a: &str, b: &str| format!("{top}[[jobs]]\noutput = \"{a}\"\n[[jobs]]\noutput = \"{b}\"\n");
    let absolute = dir.join("a.png");
    std::fs::create_dir(dir.join("sub")).unwrap();
    std::fs::write(dir.join("real.png"), b"x").unwrap();
    std::os::unix::fs::symlink("real.png", dir.join("link.png")).unwrap();
    for (a, b) in [
        ("a.png", "sub/../a.png"),
        ("a.png", "./new/../a.png"),
        ("a.png", absolute.to_str().unwrap()),
        ("real.png", "link.png"),
    ] {
        let file = write_jobs(&dir, &two(a, b));
        let err = batch::load(&file).expect_err(b).to_string();
        assert!(
            err.contains("jobs[1].output") && err.contains("also written by jobs[0]"),
            "{a} and {b}: {err}"
        );
        // The other spelling is named where it differs.
        assert!(err.contains(" (as ") || !b.contains(".."), "{err}");
    }
    let file = write_jobs(&dir, &two("a.png", "sub/a.png"));
    batch::load(&file).unwrap_or_else(|e| panic!("{e}"));

    // An output that is not a regular file is refused before the device is opened.
    let made = Command::new("mkfifo").arg(dir.join("pipe.png")).status();
    assert!(made.expect("mkfifo").success());
    let file = write_jobs(&dir, &two("ok.png", "pipe.png"));
    let mut b = batch::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let err = batch::run(&mut b, &validating(), &mut |_| Ok(())).expect_err("a FIFO");
    assert!(err.to_string().contains("FIFO"), "{err}");
    assert!(!dir.join("ok.png").exists(), "rendered before refusing");
}

#[test]
fn shards_render_every_image_exactly_once() {
    for count in [1, 2, 3, 5] {
        let dir = temp_dir(&format!("shard-{count}"));
        write_jobs(&dir, JOBS);
        let mut all = Vec::new();
        for index in 0..count {
            let shard = format!("{index}/{count}");
            let stdout = assert_ok(&render(&dir, &["--batch", "jobs.toml", "--shard", &shard]));
            let mine = rendered(&stdout);
            // Round-robin: image k (file order) goes to shard k mod N.
            let expect: Vec<String> = (0..7)
                .filter(|k| k % count == index)
                .map(|k| format!("out/{}", FILE_ORDER[k]))
                .collect();
            assert_eq!(mine, expect, "shard {shard}:\n{stdout}");
            all.extend(mine);
        }
        all.sort();
        let before = all.len();
        all.dedup();
        assert_eq!(
            before,
            all.len(),
            "an image rendered twice with {count} shards"
        );
        assert_eq!(all.len(), 7, "{count} shards");
        assert_eq!(files(&dir.join("out")), IMAGES, "{count} shards");
    }
}

#[test]
fn gnu_parallel_example_from_the_readme() {
    let found = Command::new("sh")
        .args(["-c", "command -v parallel"])
        .output()
        .expect("run sh");
    assert!(
        found.status.success(),
        "GNU parallel is missing: apt install parallel (scripts/run.sh installs it)"
    );
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("read README.md");
    let command = readme
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("parallel render --batch jobs.toml"))
        .expect("README.md shows a `parallel render --batch jobs.toml ...` command");
    assert_eq!(
        command,
        "parallel render --batch jobs.toml --shard {}/4 ::: 0 1 2 3"
    );

    let dir = temp_dir("parallel");
    write_jobs(&dir, JOBS);
    let path = common::path_with_binaries();
    let o = Command::new("sh")
        .args(["-c", command])
        .current_dir(&dir)
        .env("PATH", path)
        // parallel keeps its state (the citation notice) under $HOME.
        .env("HOME", &dir)
        .env("VKSHADE_VALIDATE", "1")
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .output()
        .expect("run parallel");
    let stdout = assert_ok(&o);
    let mut done = rendered(&stdout);
    done.sort();
    let expect: Vec<String> = IMAGES.iter().map(|n| format!("out/{n}")).collect();
    assert_eq!(done, expect, "each image exactly once:\n{stdout}");
    assert_eq!(files(&dir.join("out")), IMAGES);

    // The same images as one process renders.
    let single = temp_dir("parallel-single");
    write_jobs(&single, JOBS);
    assert_ok(&render(&single, &["--batch", "jobs.toml"]));
    for name in IMAGES {
        let d = max_diff(&dir.join("out").join(name), &single.join("out").join(name));
        assert!(
            d <= 1,
            "{name} differs by {d}/255 between parallel shards and one process"
        );
    }
}

/// Loads `jobs` from a folder holding scene.toml (2 lights) and expects an error naming the
/// jobs file and each of `parts`.
#[track_caller]
fn assert_bad(jobs: &str, parts: &[&str]) {
    let dir = temp_dir("bad");
    let file = write_jobs(&dir, jobs);
    let err = batch::load(&file).expect_err(jobs).to_string();
    assert!(
        err.starts_with(&format!("{}: ", file.display())),
        "does not start with the file name: {err}"
    );
    for part in parts {
        assert!(err.contains(part), "{part:?} missing from: {err}");
    }
    assert!(!err.contains('\n'), "not one line: {err}");
}

#[test]
fn bad_jobs_files_name_the_file_job_field_and_fix() {
    let top = "scene = \"scene.toml\"\n";
    let job = |fields: &str| format!("{top}[[jobs]]\noutput = \"a.png\"\n{fields}\n");
    assert_bad(
        &job("camra = { eye = [0.0, 0.0, 1.0] }"),
        &[
            "jobs[0] (line 2)",
            "unknown field `camra`",
            "expected one of",
        ],
    );
    assert_bad(
        "[[jobs]]\noutput = \"a.png\"\n",
        &["jobs[0].scene", "give scene = "],
    );
    assert_bad(
        "[[jobs]]\noutput = \"a.png\"\nscene = \"nope.toml\"\n",
        &[
            "jobs[0].scene",
            "nope.toml",
            "cannot read",
            "relative to its folder",
        ],
    );
    assert_bad(
        &job("lights = [{ index = 2, position = [0.0, 1.0, 0.0] }]"),
        &["jobs[0].lights[0].index", "2 light(s), use 0 to 1"],
    );
    assert_bad(
        &job("lights = [{ index = 1, position = [0.0, 1.0, 0.0] }]"),
        &[
            "jobs[0].lights[0].position",
            "directional",
            "give direction instead",
        ],
    );
    assert_bad(
        &job("lights = [{ index = 0, direction = [0.0, 1.0, 0.0] }]"),
        &["jobs[0].lights[0].direction", "give position instead"],
    );
    assert_bad(
        &format!("{top}[[jobs]]\noutput = \"a.png\"\n[[jobs]]\noutput = \"b.png\"\ncamera = {{ eye = [0.0, 0.0, 0.0] }}\n"),
        &["jobs[1].camera.target", "equals camera.eye", "move the target"],
    );
    assert_bad(
        &format!(
            "{top}[[jobs]]\noutput = \"a.png\"\n[[jobs]]\noutput = \"a.png\"\nmode = \"flat\"\n"
        ),
        &[
            "jobs[1].output",
            "a.png is also written by jobs[0]",
            "its own output",
        ],
    );
    assert_bad(
        &format!("{top}[[jobs]]\noutput = \"s.png\"\nframes = 2\norbit = {{}}\n[[jobs]]\noutput = \"s-0001.png\"\n"),
        &["jobs[1].output", "s-0001.png is also written by jobs[0]"],
    );
    assert_bad(&job("frames = 4"), &["jobs[0].frames", "orbit = {}"]);
    assert_bad(&job("orbit = {}"), &["jobs[0].frames", "frames = 36"]);
    assert_bad(
        &job("frames = 0\norbit = {}"),
        &["jobs[0].frames", "use 1 to 100000"],
    );
    assert_bad(
        &job("frames = 3\norbit = { radius = 0.0 }"),
        &["jobs[0].orbit.radius", "> 0"],
    );
    assert_bad(
        &job("frames = 3\norbit = {}\nkeyframes = [{}, {}]"),
        &["jobs[0].orbit", "not both"],
    );
    assert_bad(
        &job("frames = 3\nkeyframes = [{ eye = [1.0, 0.0, 4.0] }]"),
        &["jobs[0].keyframes", "at least two"],
    );
    assert_bad(
        &job("frames = 3\nkeyframes = [{ fov_y_deg = 30.0 }, { fov_y_deg = 200.0 }]"),
        &["jobs[0].keyframes[1].fov_y_deg", "use e.g. 45"],
    );
    // Keyframes that are fine alone but pass through the target between them.
    assert_bad(
        &job("frames = 3\nkeyframes = [{ eye = [0.0, 0.0, 4.0] }, { eye = [0.0, 0.0, -4.0] }]"),
        &["jobs[0].frames", "frame 1: camera.target equals camera.eye"],
    );
    assert_bad(&job("width = 0"), &["jobs[0].width", "use 1 to 16384"]);
    assert_bad(
        &job("mode = \"all\""),
        &["jobs[0] (line 2)", "unknown variant `all`"],
    );
    assert_bad(
        &format!("{top}[[jobs]]\nmode = \"flat\"\n"),
        &["jobs[0] (line 2)", "missing field `output`"],
    );
    assert_bad(top, &["top level", "no jobs", "[[jobs]]"]);
    assert_bad("scene = \n", &["line 1, column"]);
    assert_bad(
        "scene = \"scene.toml\"\njob = []\n",
        &["unknown field `job`"],
    );
}

#[test]
fn bad_jobs_file_on_the_command_line_writes_nothing() {
    let dir = temp_dir("bad-cli");
    write_jobs(
        &dir,
        "scene = \"scene.toml\"\n[[jobs]]\noutput = \"a.png\"\n[[jobs]]\noutput = \"b.png\"\nwidth = -3\n",
    );
    let o = render(&dir, &["--batch", "jobs.toml"]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("jobs.toml: jobs[1].width: -3 is out of range"),
        "{err}"
    );
    assert_eq!(
        files(&dir),
        ["jobs.toml", "scene.toml", "torus.toml"],
        "a bad batch wrote something"
    );

    for (args, part) in [
        (
            &["--batch", "jobs.toml", "--shard", "4/4"][..],
            "use 0/4 to 3/4",
        ),
        (&["--batch", "jobs.toml", "--shard", "two"][..], "I/N"),
        (&["--shard", "0/2"][..], "--batch"),
        (
            &["--batch", "jobs.toml", "-o", "x.png"][..],
            "cannot be used with",
        ),
    ] {
        let o = render(&dir, args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(part), "{args:?}: {part:?} missing from {err}");
    }
}

#[test]
fn readme_shows_the_example_jobs_file_and_it_loads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("assets/batch/example.toml");
    let example = std::fs::read_to_string(&file).expect("read the example");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("read README.md");
    assert!(
        readme.contains(&example),
        "README.md must show assets/batch/example.toml verbatim"
    );
    let b = batch::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.images.len(), 1 + 1 + 36 + 24);
    let out = root.join("assets/batch/../../out/batch");
    let names: Vec<PathBuf> = b.images.iter().map(|i| i.output.clone()).collect();
    for name in [
        "default.png",
        "low-left.png",
        "turntable-0000.png",
        "turntable-0035.png",
        "fly-0023.png",
    ] {
        assert!(
            names.contains(&out.join(name)),
            "{name} not among {names:?}"
        );
    }
}
