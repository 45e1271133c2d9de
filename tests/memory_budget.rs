//! The memory budget (src/budget.rs): the estimate bounds what real runs use, and a job over
//! budget is refused before anything large is allocated, naming the figure, the limit and the
//! fix.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-budget-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene (a few hundred bytes) of `objects` spheres of `segments` segments at `width`×`height`.
fn scene(dir: &Path, objects: usize, segments: u32, width: u32, height: u32) -> PathBuf {
    let mut text = format!(
        "[image]\nwidth = {width}\nheight = {height}\n\
         [camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\n"
    );
    for i in 0..objects {
        text += &format!(
            "[[objects]]\nshape = {{ kind = \"sphere\", segments = {segments} }}\n\
             translate = [{}.0, 0.0, 0.0]\nscale = 0.5\n",
            i as i32 - objects as i32 / 2
        );
    }
    let path = dir.join(format!("s{objects}x{segments}-{width}x{height}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The `memory` line's peak and estimate, in MiB.
fn peak_and_estimate(stdout: &str) -> (f64, f64) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("memory"))
        .unwrap_or_else(|| panic!("no memory line:\n{stdout}"));
    let mib = |after: &str| {
        let rest = line.split(after).nth(1).unwrap().trim_start();
        let mut words = rest.split_whitespace();
        let value: f64 = words.next().unwrap().parse().unwrap();
        match words.next().unwrap().trim_end_matches(',') {
            "MiB" => value,
            "GiB" => value * 1024.0,
            unit => panic!("unit {unit} in {line}"),
        }
    };
    (mib("peak"), mib("estimate"))
}

#[test]
fn the_estimate_bounds_the_peak_of_real_runs() {
    let dir = folder("bounds");
    let cases: [(PathBuf, &[&str]); 5] = [
        (scene(&dir, 1, 8, 64, 48), &["--mode", "phong"]),
        (scene(&dir, 1, 1024, 64, 48), &["--mode", "flat"]),
        (scene(&dir, 2, 1024, 256, 192), &["--mode", "all"]),
        (
            scene(&dir, 1, 32, 2048, 2048),
            &["--mode", "phong", "-o", "x.exr"],
        ),
        (
            scene(&dir, 1, 64, 1024, 768),
            &["--mode", "all", "--msaa", "4", "--supersample", "2"],
        ),
    ];
    for (path, args) in &cases {
        let mut all = vec![path.to_str().unwrap()];
        all.extend_from_slice(args);
        if !args.contains(&"-o") {
            all.extend(["-o", "x.png"]);
        }
        let o = common::run_render(&dir, &all);
        let (peak, estimate) = peak_and_estimate(&common::assert_ok(&o));
        eprintln!("{all:?}: peak {peak:.0} MiB, estimate {estimate:.0} MiB");
        assert!(
            peak <= estimate,
            "{all:?}: peak {peak} MiB above the estimate {estimate} MiB"
        );
        assert!(
            estimate <= 3.0 * peak + 128.0,
            "{all:?}: estimate {estimate} MiB far above the peak {peak} MiB"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn many_large_objects_are_refused_before_they_are_built() {
    let dir = folder("geometry");
    // A few hundred bytes asking for 12 spheres of 33 M triangles each (about 25 GB).
    let path = scene(&dir, 12, 4096, 64, 48);
    assert!(std::fs::metadata(&path).unwrap().len() < 1500);
    let t = Instant::now();
    let o = common::run_render(
        &dir,
        &[path.to_str().unwrap(), "--max-memory", "3G", "-o", "x.png"],
    );
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("objects[") && err.contains("].shape"), "{err}");
    assert!(err.contains("3.0 GiB (--max-memory)"), "{err}");
    assert!(
        err.contains("lower the tessellation or the number of objects"),
        "{err}"
    );
    // Refused at the object that would not fit, not after building them all.
    assert!(t.elapsed().as_secs() < 30, "took {:?}", t.elapsed());
    assert!(!dir.join("x.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_job_over_budget_is_refused_with_the_figure_the_limit_and_the_fix() {
    let dir = folder("job");
    let path = scene(&dir, 1, 16, 4000, 4000);
    let o = common::run_render(
        &dir,
        &[
            path.to_str().unwrap(),
            "--mode",
            "all",
            "--max-memory",
            "512M",
            "-o",
            "x.png",
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    for part in [
        "in 5 mode(s) needs about",
        "render targets",
        "frames",
        "over the memory budget of 512.0 MiB (--max-memory)",
        "lower image.width/height",
    ] {
        assert!(err.contains(part), "no {part:?} in:\n{err}");
    }
    assert!(!dir.join("x-flat.png").exists());
    // The same job fits a larger budget's estimate (--explain stops before rendering).
    let o = common::run_render(
        &dir,
        &[
            path.to_str().unwrap(),
            "--mode",
            "all",
            "--max-memory",
            "64G",
            "--explain",
        ],
    );
    common::assert_ok(&o);
    // A bad size is a usage error.
    let o = common::run_render(&dir, &[path.to_str().unwrap(), "--max-memory", "lots"]);
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn batches_generated_normals_and_process_limits_count_too() {
    let dir = folder("more");
    // A batch image over budget is refused before the device is opened.
    let scene_path = scene(&dir, 1, 8, 64, 48);
    let jobs = format!(
        "scene = {:?}\n[[jobs]]\noutput = \"big.png\"\nwidth = 12000\nheight = 12000\n",
        scene_path.file_name().unwrap().to_str().unwrap()
    );
    std::fs::write(dir.join("jobs.toml"), jobs).unwrap();
    let o = common::run_render(&dir, &["--batch", "jobs.toml", "--max-memory", "1G"]);
    let err = common::assert_fails(&o);
    assert!(
        err.contains("jobs[0]: big.png needs about") && err.contains("1.0 GiB (--max-memory)"),
        "{err}"
    );
    assert!(!dir.join("big.png").exists());
    // Generated normals may split vertices: counted before the sphere is built.
    let gen = dir.join("gen.toml");
    let text = std::fs::read_to_string(scene(&dir, 1, 4096, 64, 48)).unwrap().replace(
        "segments = 4096 }",
        "segments = 4096, rings = 2048 }\nnormals = { source = \"generate\", crease_deg = 1.0 }",
    );
    std::fs::write(&gen, text).unwrap();
    let t = Instant::now();
    let o = common::run_render(
        &dir,
        &[
            gen.to_str().unwrap(),
            "--max-memory",
            "2100M",
            "-o",
            "g.png",
        ],
    );
    let err = common::assert_fails(&o);
    assert!(err.contains("objects[0].shape"), "{err}");
    assert!(t.elapsed().as_secs() < 30);
    // Under `ulimit -v` the default budget is what the process may map, not the machine.
    let o = Command::new("sh")
        .env("VKSHADE_CACHE_DIR", common::cache_dir())
        .arg("-c")
        .arg(format!(
            "ulimit -v 3000000 && exec {} {} --mode all --width 6000 --height 6000 -o x.png",
            env!("CARGO_BIN_EXE_render"),
            scene_path.display()
        ))
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = common::assert_fails(&o);
    assert!(
        err.contains("available to this process") && err.contains("needs about"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
